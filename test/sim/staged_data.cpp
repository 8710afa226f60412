// The simulator tests run from test/sim/ of the build tree, not beside share/hitflux: they read
// the data files the build staged (scenarios, viewer).
#include "hitflux/sim/data_files.hpp"

namespace {

const bool kStagedDataChosen = [] {
  hitflux::sim::set_data_directory(HITFLUX_SIM_DATA_BUILD);
  return true;
}();

}  // namespace
