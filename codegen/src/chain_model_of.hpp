// The validated chain as the library's constant ChainModel<N>: what the
// emitter prints as kChain, and what the front end's fuzz target evaluates
// the double-scalar algorithms on. Generator-side only. Rotations arrive
// already snapped by the front end (urdf_chain.cpp).
#pragma once

#include <cmath>
#include <cstddef>

#include "chain_description.hpp"
#include "hitflux/chain_model.hpp"

namespace hitflux::codegen {

template <int N>
ChainModel<N> to_chain_model(const ChainDescription& d) {
  ChainModel<N> c;
  for (std::size_t i = 0; i < static_cast<std::size_t>(N); ++i) {
    const ChainJoint& src = d.joints[i];
    JointData& j = c.joints[i];
    j.name = src.name;
    j.child_link = src.child_link;
    j.type = src.kind == JointKind::kPrismatic ? JointType::kPrismatic : JointType::kRevolute;
    for (int r = 0; r < 3; ++r) {
      for (int col = 0; col < 3; ++col) {
        j.origin.rotation[3 * static_cast<std::size_t>(r) + static_cast<std::size_t>(col)] =
            src.origin_rotation(r, col);
      }
      j.origin.translation[static_cast<std::size_t>(r)] = src.origin_translation(r);
      j.axis[static_cast<std::size_t>(r)] = src.axis(r);
      j.com[static_cast<std::size_t>(r)] = src.inertial.com(r);
    }
    j.lower = src.lower;
    j.upper = src.upper;
    j.velocity = src.velocity;
    j.effort = src.effort;
    j.mass = src.inertial.mass;
    const Eigen::Matrix3d& I = src.inertial.inertia;
    j.inertia = {I(0, 0), I(0, 1), I(0, 2), I(1, 1), I(1, 2), I(2, 2)};
  }
  for (int r = 0; r < 3; ++r) {
    for (int col = 0; col < 3; ++col) {
      c.tool.rotation[3 * static_cast<std::size_t>(r) + static_cast<std::size_t>(col)] =
          d.tool_rotation(r, col);
    }
    c.tool.translation[static_cast<std::size_t>(r)] = d.tool_translation(r);
  }
  return c;
}

}  // namespace hitflux::codegen
