# hitflux-sim on the Open Dynamics Engine (Debian libode-dev,
# no CMake package: pkg-config) with scenarios in TOML (toml++).
find_package(PkgConfig REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
find_package(tomlplusplus REQUIRED)

# The simulator: ODE world, arm from the generated chain constants, scenario
# files, hit runs and their reports.
file(GLOB HITFLUX_EXPERIMENT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/experiments/*.cpp)
add_library(hitflux_sim STATIC src/environment.cpp src/scenario.cpp src/report.cpp src/experiment.cpp
                               src/robot_link.cpp src/replay.cpp src/data_files.cpp
                               ${HITFLUX_EXPERIMENT_SOURCES})
add_library(hitflux::sim ALIAS hitflux_sim)
set_target_properties(hitflux_sim PROPERTIES EXPORT_NAME sim)

# The shipped tools' robots: HITFLUX_ROBOTS, as the type list hitflux::sim::ShippedRobots.
set(HITFLUX_SHIPPED_ROBOT_INCLUDES "")
set(HITFLUX_SHIPPED_ROBOT_TYPES "")
set(HITFLUX_SHIPPED_ROBOT_TARGETS "")
foreach(robot IN LISTS HITFLUX_ROBOTS)
  string(APPEND HITFLUX_SHIPPED_ROBOT_INCLUDES "#include \"hitflux/robots/${robot}.hpp\"\n")
  list(APPEND HITFLUX_SHIPPED_ROBOT_TYPES "::hitflux::robots::${robot}::Robot")
  list(APPEND HITFLUX_SHIPPED_ROBOT_TARGETS hitflux_${robot})
endforeach()
list(JOIN HITFLUX_SHIPPED_ROBOT_TYPES ", " HITFLUX_SHIPPED_ROBOT_TYPES)
set(HITFLUX_SIM_GENERATED_INCLUDE ${CMAKE_CURRENT_BINARY_DIR}/include)
configure_file(cmake/shipped_robots.hpp.in
               ${HITFLUX_SIM_GENERATED_INCLUDE}/hitflux/sim/shipped_robots.hpp @ONLY)

target_include_directories(hitflux_sim PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${HITFLUX_SIM_GENERATED_INCLUDE}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
find_package(Threads REQUIRED)
target_link_libraries(hitflux_sim PUBLIC hitflux ${HITFLUX_SHIPPED_ROBOT_TARGETS} PkgConfig::ODE
                      hitflux_port hitflux_port_emulator hitflux_port_rt Threads::Threads
                      PRIVATE tomlplusplus::tomlplusplus $<BUILD_INTERFACE:hitflux_warnings>)

set(HITFLUX_SIM_SCENARIO_DIR ${CMAKE_CURRENT_SOURCE_DIR}/scenarios CACHE INTERNAL "hitflux-sim scenarios")

# The data files (hitflux/sim/data_files.hpp): share/hitflux beside the executables' directory,
# in the build tree (sim/../share/hitflux) as in an install (bin/../share/hitflux).
set(HITFLUX_SIM_DATA_BUILD ${PROJECT_BINARY_DIR}/share/hitflux CACHE INTERNAL "staged share/hitflux")
file(GLOB HITFLUX_SIM_SCENARIOS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/*.toml)
set(HITFLUX_SIM_STAGED "")
foreach(file IN LISTS HITFLUX_SIM_SCENARIOS)
  get_filename_component(name ${file} NAME)
  list(APPEND HITFLUX_SIM_STAGED ${HITFLUX_SIM_DATA_BUILD}/scenarios/${name})
  add_custom_command(OUTPUT ${HITFLUX_SIM_DATA_BUILD}/scenarios/${name}
                     COMMAND ${CMAKE_COMMAND} -E copy ${file} ${HITFLUX_SIM_DATA_BUILD}/scenarios/${name}
                     DEPENDS ${file} VERBATIM)
endforeach()
foreach(name viewer.html.in viewer.js)
  list(APPEND HITFLUX_SIM_STAGED ${HITFLUX_SIM_DATA_BUILD}/viewer/${name})
  add_custom_command(OUTPUT ${HITFLUX_SIM_DATA_BUILD}/viewer/${name}
                     COMMAND ${CMAKE_COMMAND} -E copy ${PROJECT_SOURCE_DIR}/viewer/${name}
                             ${HITFLUX_SIM_DATA_BUILD}/viewer/${name}
                     DEPENDS ${PROJECT_SOURCE_DIR}/viewer/${name} VERBATIM)
endforeach()
add_custom_target(hitflux_sim_data ALL DEPENDS ${HITFLUX_SIM_STAGED})
install(DIRECTORY scenarios/ DESTINATION ${CMAKE_INSTALL_DATADIR}/hitflux/scenarios)
install(FILES ${PROJECT_SOURCE_DIR}/viewer/viewer.html.in ${PROJECT_SOURCE_DIR}/viewer/viewer.js
        DESTINATION ${CMAKE_INSTALL_DATADIR}/hitflux/viewer)

# --- The replay viewer. three.js (and the browser tests' playwright-core) are vendored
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
    # three.js and its MIT licence beside the viewer script, in the build tree and the install.
    COMMAND ${CMAKE_COMMAND} -E make_directory ${HITFLUX_SIM_DATA_BUILD}/viewer
    COMMAND ${CMAKE_COMMAND} -E copy_if_different
            ${HITFLUX_VIEWER_BUILD}/node_modules/three/build/three.module.min.js
            ${HITFLUX_SIM_DATA_BUILD}/viewer/three.module.min.js
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${HITFLUX_VIEWER_BUILD}/node_modules/three/LICENSE
            ${HITFLUX_SIM_DATA_BUILD}/viewer/three.LICENSE
    VERBATIM)
  add_dependencies(hitflux_sim hitflux_viewer_packages)
  install(FILES ${HITFLUX_SIM_DATA_BUILD}/viewer/three.module.min.js
                ${HITFLUX_SIM_DATA_BUILD}/viewer/three.LICENSE
          DESTINATION ${CMAKE_INSTALL_DATADIR}/hitflux/viewer)
  set(HITFLUX_VIEWER_PACKAGES ON CACHE INTERNAL "")
else()
  message(STATUS "hitflux: three.js is not vendored (HITFLUX_BUILD_VIEWER=${HITFLUX_BUILD_VIEWER}): "
                 "hitflux-sim and hitflux-plan cannot write replay viewer pages")
  set(HITFLUX_VIEWER_PACKAGES OFF CACHE INTERNAL "")
endif()
add_dependencies(hitflux_sim hitflux_sim_data)
target_compile_definitions(hitflux_sim PRIVATE
                           HITFLUX_SIM_VIEWER_BUILT=$<BOOL:${HITFLUX_VIEWER_PACKAGES}>)

install(TARGETS hitflux_sim EXPORT hitfluxTargets)
install(DIRECTORY include/hitflux DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${HITFLUX_SIM_GENERATED_INCLUDE}/hitflux/sim/shipped_robots.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/hitflux/sim)

add_executable(hitflux-sim hitflux_sim.cpp)
target_link_libraries(hitflux-sim PRIVATE hitflux_sim hitflux_warnings)
install(TARGETS hitflux-sim)

# --- hitflux-plan (hit feasibility, placement) ---
add_executable(hitflux-plan hitflux_plan.cpp plan_place.cpp)
target_link_libraries(hitflux-plan PRIVATE hitflux_sim hitflux_warnings)
install(TARGETS hitflux-plan)

# The per-robot timing tool (hitflux_add_timing_test) for installed packages.
install(FILES ${PROJECT_SOURCE_DIR}/cmake/hitfluxTiming.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hitflux)
install(FILES ${PROJECT_SOURCE_DIR}/test/bench/robot_timing.cpp
              ${PROJECT_SOURCE_DIR}/test/bench/timing_states.hpp
              ${PROJECT_SOURCE_DIR}/test/bench/timing_table.cmake
        DESTINATION ${CMAKE_INSTALL_DATADIR}/hitflux/timing)
