# RT runner tests (port/rt): Linux only, as the runner.
if(TARGET hitflux_port_rt)
  hitflux_add_test(test_rt_runner test_rt_runner.cpp)
  target_include_directories(test_rt_runner PRIVATE ${PROJECT_SOURCE_DIR}/test)
  target_link_libraries(test_rt_runner PRIVATE hitflux_port_rt)
  # Own executable: it replaces the global operator new.
  hitflux_add_test(test_rt_runner_no_alloc test_rt_runner_no_alloc.cpp)
  target_include_directories(test_rt_runner_no_alloc PRIVATE ${PROJECT_SOURCE_DIR}/test)
  target_link_libraries(test_rt_runner_no_alloc PRIVATE hitflux_port_rt hitflux_test_allocation_counter)
endif()
