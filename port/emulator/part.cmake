# Robot-link emulator: header-only (emulator.hpp, wire.hpp,
# fault_injection.hpp, virtual_link.hpp portable C++20 + Eigen; udp.hpp Linux),
# and the UDP robot-side tool.
add_library(hitflux_port_emulator INTERFACE)
add_library(hitflux::port_emulator ALIAS hitflux_port_emulator)
add_library(hitflux::port_testing ALIAS hitflux_port_emulator)
target_link_libraries(hitflux_port_emulator INTERFACE hitflux_port)
set_target_properties(hitflux_port_emulator PROPERTIES EXPORT_NAME port_testing)
install(TARGETS hitflux_port_emulator EXPORT hitfluxTargets)

if(CMAKE_SYSTEM_NAME STREQUAL "Linux")
  add_executable(hitflux-robot-emulator ${CMAKE_CURRENT_LIST_DIR}/robot_emulator_main.cpp)
  target_link_libraries(hitflux-robot-emulator PRIVATE hitflux_port_emulator hitflux_warnings)
  add_executable(hitflux-mirror-client ${CMAKE_CURRENT_LIST_DIR}/mirror_client_main.cpp)
  target_link_libraries(hitflux-mirror-client PRIVATE hitflux_port_emulator hitflux_warnings)
  install(TARGETS hitflux-robot-emulator hitflux-mirror-client)
endif()
