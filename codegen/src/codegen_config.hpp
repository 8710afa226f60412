// Per-robot generator configuration (codegen/robots/<name>.codegen): which
// chain of the URDF to generate, the tool offset, and how to name the output.
//
// Format: one `key = value` per line; '#' starts a comment; blank lines are
// ignored. Keys:
//   name      C++ identifier; names the generated files and namespace (required)
//   base      URDF base link (required)
//   tip       URDF tip link (required)
//   tool_xyz  three numbers, m, tool point in the tip link frame (default 0 0 0)
//   tool_rpy  three numbers, rad, URDF roll-pitch-yaw of the tool frame (default 0 0 0)
//   namespace C++ namespace of the generated code (default hitflux::robots::<name>)
//   acceleration_limits  one number > 0 per joint, rad/s^2 (m/s^2 prismatic): the
//             commanded joint acceleration bound (default: none, +inf)
//   jerk_limits          one number > 0 per joint, rad/s^3 (m/s^3): the commanded
//             joint jerk bound (default: none, +inf)
#pragma once

#include <map>
#include <string>
#include <vector>

#include "chain_description.hpp"

namespace hitflux::codegen {

struct CodegenConfig {
  std::string name;
  std::string cpp_namespace;
  ChainOptions chain;
  /// Per joint, empty when the file gives none (checked against the chain's joint count).
  std::vector<double> acceleration_limits, jerk_limits;
  /// The keys the file gave, with their values as written.
  std::map<std::string, std::string> given;
};

/// Reads and validates a config file. Throws ModelError("config '<path>' line
/// N: ...") on an unknown or duplicate key, a malformed value or a missing
/// required key.
CodegenConfig read_codegen_config(const std::string& path);

}  // namespace hitflux::codegen
