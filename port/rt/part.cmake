# Linux real-time runner (port/include/hitflux/port/rt_runner.hpp).
if(CMAKE_SYSTEM_NAME STREQUAL "Linux")
  find_package(Threads REQUIRED)
  add_library(hitflux_port_rt STATIC ${CMAKE_CURRENT_LIST_DIR}/rt_runner.cpp)
  add_library(hitflux::port_rt ALIAS hitflux_port_rt)
  target_link_libraries(hitflux_port_rt PUBLIC hitflux_port Threads::Threads
                        PRIVATE $<BUILD_INTERFACE:hitflux_warnings>)
  # The runner paced by an in-process robot end: settings report and latency figures.
  add_executable(hitflux-rt-selftest ${CMAKE_CURRENT_LIST_DIR}/rt_selftest_main.cpp)
  target_link_libraries(hitflux-rt-selftest PRIVATE hitflux_port_rt hitflux_warnings)
  set_target_properties(hitflux_port_rt PROPERTIES EXPORT_NAME port_rt)
  install(TARGETS hitflux_port_rt EXPORT hitfluxTargets)
  install(TARGETS hitflux-rt-selftest)
else()
  message(STATUS "hitflux: RT runner skipped (Linux only)")
endif()
