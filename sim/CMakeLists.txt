# hitflux-sim, the main job. The ODE simulation port (issue 4) lands here.
add_executable(hitflux-sim hitflux_sim.cpp)
target_link_libraries(hitflux-sim PRIVATE hitflux_iiwa7 hitflux_iiwa14_pybullet hitflux_warnings)
install(TARGETS hitflux-sim)
