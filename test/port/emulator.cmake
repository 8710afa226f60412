# Robot-link emulator tests.
hitflux_add_test(test_emulator test_emulator.cpp test_emulator_wire.cpp test_emulator_faults.cpp)
target_link_libraries(test_emulator PRIVATE hitflux_port_emulator)

if(CMAKE_SYSTEM_NAME STREQUAL "Linux")
  find_package(Threads REQUIRED)
  hitflux_add_test(test_emulator_udp test_emulator_udp.cpp)
  target_link_libraries(test_emulator_udp PRIVATE hitflux_port_emulator Threads::Threads)
endif()

# No heap on the emulator's cycle (own executable: it replaces the global operator new).
if(CMAKE_SYSTEM_NAME STREQUAL "Linux")
  hitflux_add_test(test_emulator_no_alloc test_emulator_no_alloc.cpp)
  target_link_libraries(test_emulator_no_alloc PRIVATE hitflux_port_emulator
                        hitflux_test_allocation_counter)
endif()
