# hitflux-sim, the main job, on the Open Dynamics Engine (Debian libode-dev,
# no CMake package: pkg-config) with scenarios in TOML (toml++).
find_package(PkgConfig REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
find_package(tomlplusplus REQUIRED)

# The simulator: ODE world, arm from the generated chain constants, scenario
# files, hit runs and their reports.
file(GLOB HITFLUX_EXPERIMENT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/experiments/*.cpp)
add_library(hitflux_sim STATIC src/environment.cpp src/scenario.cpp src/report.cpp src/experiment.cpp
                               src/robot_link.cpp
                               ${HITFLUX_EXPERIMENT_SOURCES})
target_include_directories(hitflux_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hitflux_sim PUBLIC hitflux hitflux_iiwa7 hitflux_iiwa14_pybullet PkgConfig::ODE
                      hitflux_port hitflux_port_emulator hitflux_port_rt
                      PRIVATE tomlplusplus::tomlplusplus hitflux_warnings)

set(HITFLUX_SIM_SCENARIO_DIR ${CMAKE_CURRENT_SOURCE_DIR}/scenarios CACHE INTERNAL "hitflux-sim scenarios")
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
