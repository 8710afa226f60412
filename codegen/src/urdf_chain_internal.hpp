// Pieces of the URDF front end below load_chain(), exposed so tests can feed
// them models that urdfdom itself would never produce (e.g. with NaNs).
#pragma once

#include <urdf_model/model.h>

#include <string>

#include "chain_description.hpp"

namespace hitflux::codegen {

/// Throws ModelError unless both link names are non-empty and the tool offset
/// is finite.
void validate_chain_options(const ChainOptions& options);

/// Validates `model` and extracts the chain selected by `options`; `source`
/// (the URDF path) is quoted in messages. Leaves urdf_sha256 empty.
ChainDescription extract_chain(const urdf::ModelInterface& model, const ChainOptions& options,
                               const std::string& source);

/// Looks for kinematic loops directly in the URDF XML, before urdfdom builds
/// (or fails to build) a tree: a link that is the child of several joints, or
/// a link that is its own ancestor. Returns a description of the first loop
/// found, or "" if there is none (also for text that is not a URDF).
std::string describe_kinematic_loops(const std::string& urdf_xml);

}  // namespace hitflux::codegen
