find_package(benchmark REQUIRED)
add_executable(hitflux-bench-model bench_model.cpp)
target_include_directories(hitflux-bench-model PRIVATE ${PROJECT_SOURCE_DIR}/test)
target_compile_definitions(hitflux-bench-model PRIVATE
  HITFLUX_ROBOTS_DIR="${PROJECT_SOURCE_DIR}/codegen/robots")
target_link_libraries(hitflux-bench-model PRIVATE hitflux_iiwa7 hitflux_iiwa14_pybullet hitflux_testarm6
                      hitflux_kdl_reference benchmark::benchmark hitflux_warnings)

add_executable(hitflux-instruction-counts instruction_counts.cpp)
target_include_directories(hitflux-instruction-counts PRIVATE ${PROJECT_SOURCE_DIR}/test)
target_compile_definitions(hitflux-instruction-counts PRIVATE
  HITFLUX_ROBOTS_DIR="${PROJECT_SOURCE_DIR}/codegen/robots")
target_link_libraries(hitflux-instruction-counts PRIVATE hitflux_iiwa7 hitflux_iiwa14_pybullet
                      hitflux_testarm6 hitflux_kdl_reference hitflux_warnings)

# Controller-step latency percentiles, QP iteration counts and the inertia-QP
# step against KDL dynamics with a finite-difference Stein gradient.
add_executable(hitflux-bench-controller bench_controller.cpp)
target_include_directories(hitflux-bench-controller PRIVATE ${PROJECT_SOURCE_DIR}/test)
target_compile_definitions(hitflux-bench-controller PRIVATE
  HITFLUX_ROBOTS_DIR="${PROJECT_SOURCE_DIR}/codegen/robots")
target_link_libraries(hitflux-bench-controller PRIVATE hitflux_iiwa7 hitflux_iiwa14_pybullet
                      hitflux_testarm6 hitflux_kdl_reference benchmark::benchmark hitflux_warnings)
