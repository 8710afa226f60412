// The placement commands of hitflux-plan (sim/plan_place.cpp).
#pragma once

namespace hitflux::sim {

/// `hitflux-plan place ...`: plans one placing hit and runs it in the simulator.
int place_command(int argc, char** argv);
/// `hitflux-plan calibrate ...`: the hit-by-hit calibration loop over many targets.
int calibrate_command(int argc, char** argv);

}  // namespace hitflux::sim
