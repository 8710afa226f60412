# hitflux-sim, the main job, on the Open Dynamics Engine (Debian libode-dev,
# no CMake package: pkg-config) with scenarios in TOML (toml++).
find_package(PkgConfig REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
find_package(tomlplusplus REQUIRED)

# The simulator: ODE world, arm from the generated chain constants, scenario
# files, hit runs and their reports.
file(GLOB HITFLUX_EXPERIMENT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/experiments/*.cpp)
add_library(hitflux_sim STATIC src/environment.cpp src/scenario.cpp src/report.cpp src/experiment.cpp
                               src/robot_link.cpp src/replay.cpp
                               ${HITFLUX_EXPERIMENT_SOURCES})
target_include_directories(hitflux_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hitflux_sim PUBLIC hitflux hitflux_iiwa7 hitflux_iiwa14_pybullet PkgConfig::ODE
                      hitflux_port hitflux_port_emulator hitflux_port_rt
                      PRIVATE tomlplusplus::tomlplusplus hitflux_warnings)

set(HITFLUX_SIM_SCENARIO_DIR ${CMAKE_CURRENT_SOURCE_DIR}/scenarios CACHE INTERNAL "hitflux-sim scenarios")

# --- Issue 7: the replay viewer. three.js (and the browser tests' playwright-core) are vendored
# by `npm ci` from viewer/package-lock.json into the build tree at build time, never fetched when
# a page is opened; without npm the simulator still writes replays and `view` says what is missing.
set(HITFLUX_VIEWER_SOURCE ${PROJECT_SOURCE_DIR}/viewer)
set(HITFLUX_VIEWER_BUILD ${PROJECT_BINARY_DIR}/viewer CACHE INTERNAL "vendored viewer packages")
# Only with HITFLUX_BUILD_VIEWER=ON (cmake/hitfluxOptions.cmake checks for npm): npm ci is the one
# step of the build that uses the network.
if(HITFLUX_BUILD_VIEWER AND EXISTS ${HITFLUX_VIEWER_SOURCE}/package-lock.json)
  set(HITFLUX_VIEWER_STAMP ${HITFLUX_VIEWER_BUILD}/node_modules/.package-lock.json)
  file(MAKE_DIRECTORY ${HITFLUX_VIEWER_BUILD})
  add_custom_command(
    OUTPUT ${HITFLUX_VIEWER_STAMP}
    COMMAND ${CMAKE_COMMAND} -E copy ${HITFLUX_VIEWER_SOURCE}/package.json
            ${HITFLUX_VIEWER_SOURCE}/package-lock.json ${HITFLUX_VIEWER_BUILD}
    COMMAND ${HITFLUX_NPM} ci --no-audit --no-fund --loglevel=error
    COMMAND ${CMAKE_COMMAND} -E touch ${HITFLUX_VIEWER_STAMP}
    WORKING_DIRECTORY ${HITFLUX_VIEWER_BUILD}
    DEPENDS ${HITFLUX_VIEWER_SOURCE}/package.json ${HITFLUX_VIEWER_SOURCE}/package-lock.json
    COMMENT "npm ci: vendoring three.js and playwright-core for the replay viewer"
    VERBATIM)
  # The viewer's node scripts (browser test, screenshot, reference page builder) run from the
  # build tree, next to the node_modules they import.
  add_custom_target(hitflux_viewer_packages ALL
    DEPENDS ${HITFLUX_VIEWER_STAMP}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${HITFLUX_VIEWER_SOURCE}/chromium.mjs
            ${HITFLUX_VIEWER_SOURCE}/screenshot.mjs ${HITFLUX_VIEWER_SOURCE}/build_html.mjs
            ${HITFLUX_VIEWER_SOURCE}/viewer.js ${HITFLUX_VIEWER_SOURCE}/viewer.html.in
            ${HITFLUX_VIEWER_BUILD}
    COMMAND ${CMAKE_COMMAND} -E copy_directory ${HITFLUX_VIEWER_SOURCE}/test
            ${HITFLUX_VIEWER_BUILD}/test
    VERBATIM)
  add_dependencies(hitflux_sim hitflux_viewer_packages)
  set(HITFLUX_VIEWER_PACKAGES ON CACHE INTERNAL "")
else()
  message(STATUS "hitflux: the replay viewer's packages are not vendored (HITFLUX_BUILD_VIEWER=${HITFLUX_BUILD_VIEWER})")
  set(HITFLUX_VIEWER_PACKAGES OFF CACHE INTERNAL "")
endif()
target_compile_definitions(hitflux_sim PRIVATE
  HITFLUX_VIEWER_TEMPLATE="${HITFLUX_VIEWER_SOURCE}/viewer.html.in"
  HITFLUX_VIEWER_SCRIPT="${HITFLUX_VIEWER_SOURCE}/viewer.js"
  HITFLUX_VIEWER_THREE_MODULE="${HITFLUX_VIEWER_BUILD}/node_modules/three/build/three.module.min.js")
target_compile_definitions(hitflux_sim PRIVATE HITFLUX_SIM_SCENARIO_DIR="${HITFLUX_SIM_SCENARIO_DIR}")
find_package(Threads REQUIRED)
target_link_libraries(hitflux_sim PUBLIC Threads::Threads)

add_executable(hitflux-sim hitflux_sim.cpp)
target_link_libraries(hitflux-sim PRIVATE hitflux_sim hitflux_iiwa7 hitflux_iiwa14_pybullet hitflux_warnings)
target_compile_definitions(hitflux-sim PRIVATE HITFLUX_SIM_SCENARIO_DIR="${HITFLUX_SIM_SCENARIO_DIR}")
install(TARGETS hitflux-sim)
install(DIRECTORY scenarios/ DESTINATION ${CMAKE_INSTALL_DATADIR}/hitflux/scenarios)

# --- Issue 6: hitflux-plan (hit feasibility) ---
add_executable(hitflux-plan hitflux_plan.cpp plan_place.cpp)
target_compile_definitions(hitflux-plan PRIVATE HITFLUX_SIM_SCENARIO_DIR="${HITFLUX_SIM_SCENARIO_DIR}")
target_link_libraries(hitflux-plan PRIVATE hitflux_sim hitflux_iiwa7 hitflux_iiwa14_pybullet hitflux_warnings)
install(TARGETS hitflux-plan)
