# Real-time ports. The port layer depends on the core library and
# Eigen only, so it cross-compiles with it (port/toolchains/).
add_library(hitflux_port INTERFACE)
add_library(hitflux::port ALIAS hitflux_port)
target_include_directories(hitflux_port INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(hitflux_port INTERFACE hitflux)

# Each part registers its own targets.
include(${CMAKE_CURRENT_SOURCE_DIR}/emulator/part.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/rt/part.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/fri/part.cmake OPTIONAL)

# Installed as hitflux::port (session types, safety guard, controller cycle, wire format, links),
# hitflux::port_rt (the Linux RT runner) and hitflux::port_testing (emulator, fault injection).
set_target_properties(hitflux_port PROPERTIES EXPORT_NAME port)
install(TARGETS hitflux_port EXPORT hitfluxTargets)
install(DIRECTORY include/hitflux/port DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/hitflux)
