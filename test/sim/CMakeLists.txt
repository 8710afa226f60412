# The simulator's physics validation, scenario files and an end-to-end hit.
if(NOT TARGET hitflux_sim)
  return()  # HITFLUX_BUILD_SIM=OFF
endif()
hitflux_add_test(test_sim test_sim_physics.cpp test_sim_scenario.cpp test_sim_hit.cpp
                 test_sim_experiments.cpp)
target_link_libraries(test_sim PRIVATE hitflux_sim hitflux_iiwa7 hitflux_iiwa14_pybullet)
target_compile_definitions(test_sim PRIVATE HITFLUX_SIM_SCENARIO_DIR="${HITFLUX_SIM_SCENARIO_DIR}")

# The hit through the robot link: two processes (fork) over loopback UDP.
hitflux_add_test(test_sim_link test_sim_link.cpp)
target_link_libraries(test_sim_link PRIVATE hitflux_sim hitflux_iiwa7)
target_compile_definitions(test_sim_link PRIVATE HITFLUX_SIM_SCENARIO_DIR="${HITFLUX_SIM_SCENARIO_DIR}")
set_tests_properties(test_sim_link PROPERTIES RUN_SERIAL TRUE)
