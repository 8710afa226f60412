// Emits the straight-line C++ model of one robot (a header and a source) from
// a validated chain: the templated algorithms of include/hitflux/algorithms/
// are run on the symbolic scalar and the resulting expression graphs printed.
#pragma once

#include <string>
#include <vector>

#include "chain_description.hpp"

namespace hitflux::codegen {

struct EmitOptions {
  std::string name;            ///< C++ identifier, file stem of the outputs
  std::string cpp_namespace;   ///< e.g. hitflux::robots::iiwa7
  std::string urdf_file_name;  ///< file name only (no directories), for the banner
  ChainOptions chain;          ///< as used to extract the chain, for the banner
  /// Commanded joint acceleration (rad/s^2) and jerk (rad/s^3) bounds, one per
  /// joint, or empty: no bound (+inf in the generated code).
  std::vector<double> acceleration_limits, jerk_limits;
};

struct GeneratedFiles {
  std::string header;  ///< <name>.hpp
  std::string source;  ///< <name>.cpp
};

/// Pure function of its inputs: the same chain and options give the same bytes.
GeneratedFiles emit_robot(const ChainDescription& chain, const EmitOptions& options);

}  // namespace hitflux::codegen
