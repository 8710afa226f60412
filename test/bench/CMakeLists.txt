find_package(benchmark REQUIRED)
set(HITFLUX_BENCH_ROBOT_TARGETS "")
foreach(robot IN LISTS HITFLUX_ROBOTS)
  list(APPEND HITFLUX_BENCH_ROBOT_TARGETS hitflux_${robot})
endforeach()
add_executable(hitflux-bench-model bench_model.cpp)
target_include_directories(hitflux-bench-model PRIVATE ${PROJECT_SOURCE_DIR}/test)
target_compile_definitions(hitflux-bench-model PRIVATE
  HITFLUX_ROBOTS_DIR="${PROJECT_SOURCE_DIR}/codegen/robots")
target_link_libraries(hitflux-bench-model PRIVATE ${HITFLUX_BENCH_ROBOT_TARGETS}
                      hitflux_kdl_reference benchmark::benchmark hitflux_warnings)

add_executable(hitflux-instruction-counts instruction_counts.cpp)
target_include_directories(hitflux-instruction-counts PRIVATE ${PROJECT_SOURCE_DIR}/test)
target_compile_definitions(hitflux-instruction-counts PRIVATE
  HITFLUX_ROBOTS_DIR="${PROJECT_SOURCE_DIR}/codegen/robots")
target_link_libraries(hitflux-instruction-counts PRIVATE ${HITFLUX_BENCH_ROBOT_TARGETS} hitflux_kdl_reference hitflux_warnings)

# Controller-step latency percentiles, QP iteration counts and the inertia-QP
# step against KDL dynamics with a finite-difference Stein gradient.
add_executable(hitflux-bench-controller bench_controller.cpp)
target_include_directories(hitflux-bench-controller PRIVATE ${PROJECT_SOURCE_DIR}/test)
target_compile_definitions(hitflux-bench-controller PRIVATE
  HITFLUX_ROBOTS_DIR="${PROJECT_SOURCE_DIR}/codegen/robots")
target_link_libraries(hitflux-bench-controller PRIVATE ${HITFLUX_BENCH_ROBOT_TARGETS} hitflux_kdl_reference benchmark::benchmark hitflux_warnings)

# Instruction count of one controller cycle per state, under callgrind (instruction_counts.sh),
# on the state sets of timing_states.hpp and the fuzz_controller corpus.
add_executable(hitflux-cycle-spread cycle_spread.cpp)
target_include_directories(hitflux-cycle-spread PRIVATE ${PROJECT_SOURCE_DIR}/test)
target_compile_definitions(hitflux-cycle-spread PRIVATE
  HITFLUX_ROBOTS_DIR="${PROJECT_SOURCE_DIR}/codegen/robots"
  HITFLUX_FUZZ_DIR="${PROJECT_SOURCE_DIR}/test/fuzz")
target_link_libraries(hitflux-cycle-spread PRIVATE ${HITFLUX_BENCH_ROBOT_TARGETS} hitflux_warnings)

# The per-robot timing tool of the installed package (cmake/hitfluxTiming.cmake) for a robot
# other than iiwa7: testarm6 (6 DoF, a prismatic joint), on 10 states per mode in the test.
include(${PROJECT_SOURCE_DIR}/cmake/hitfluxTiming.cmake)
hitflux_add_timing_test(TARGET hitflux_testarm6 NAME testarm6 STATES 1000)
find_program(HITFLUX_TEST_VALGRIND valgrind)
if(HITFLUX_TEST_VALGRIND)
  add_test(NAME hitflux_timing_testarm6
           COMMAND ${CMAKE_COMMAND} -DTOOL=$<TARGET_FILE:testarm6-timing-step> -DSTATES=10
                   -DVALGRIND=${HITFLUX_TEST_VALGRIND}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/timing_table.cmake)
  set_tests_properties(hitflux_timing_testarm6 PROPERTIES PASS_REGULAR_EXPRESSION
    "baseline +[0-9]+ +[0-9]+ +[0-9]+ +[0-9]+\\.[0-9][0-9][0-9].*baseline +[0-9.]+ +[0-9.]+")
endif()

# Feasibility queries at the Fig. 8c hit points: wall time and phi_max, analytic flux gradient
# beside forward differences.
if(TARGET hitflux_sim)
  add_executable(hitflux-bench-planner bench_planner.cpp)
  target_link_libraries(hitflux-bench-planner PRIVATE hitflux_sim hitflux_iiwa7
                        hitflux_iiwa14_pybullet hitflux_warnings)
endif()
