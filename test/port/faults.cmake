# Fault-injection integration tests of the robot link: the hitting
# controller through ControllerCycle and its guard against the emulator on the
# virtual link (portable, no sockets).
hitflux_add_test(test_link_faults test_link_faults.cpp)
target_link_libraries(test_link_faults PRIVATE hitflux_port hitflux_port_emulator hitflux_iiwa7)

# No heap in the controller cycle under the RT runner (own executable: it
# replaces the global operator new).
if(TARGET hitflux_port_rt)
  hitflux_add_test(test_controller_cycle_no_alloc test_controller_cycle_no_alloc.cpp)
  target_link_libraries(test_controller_cycle_no_alloc
                        PRIVATE hitflux_port hitflux_port_emulator hitflux_port_rt hitflux_iiwa7
                                hitflux_test_allocation_counter)
endif()
