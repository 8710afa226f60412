// Fuzz target: the generator's URDF front end (codegen/src/urdf_chain.cpp).
//
// Input: a first line "BASE TIP" naming the chain's links, then the URDF bytes.
// Property: load_chain_from_text either throws ModelError with a message, or
// returns a chain the emitter can use: 1..12 joints, unit axes, orthonormal
// frames, ordered limits, positive velocity and effort limits, positive masses
// with symmetric positive-definite inertias that satisfy the triangle
// inequality, all finite; and the library's own double-scalar mass matrix of
// that chain is finite, symmetric and has a positive diagonal at a
// configuration drawn from the input. Any other exception, a crash, a
// sanitizer report or a hang (libFuzzer -timeout) is a finding.
#include <Eigen/Eigenvalues>
#include <string>

#include "chain_description.hpp"
#include "chain_model_of.hpp"
#include "fuzz_support.hpp"
#include "hitflux/algorithms/crba.hpp"
#include "hitflux/algorithms/joint_transforms.hpp"

namespace {

using hitflux::codegen::ChainDescription;
using hitflux::codegen::ChainJoint;
using hitflux::codegen::JointKind;

bool orthonormal(const Eigen::Matrix3d& R) {
  return R.allFinite() &&
         (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-9;
}

template <int N>
void check_mass_matrix(const ChainDescription& chain, unsigned seed) {
  const hitflux::ChainModel<N> model = hitflux::codegen::to_chain_model<N>(chain);
  Eigen::Matrix<double, N, 1> q;
  for (int i = 0; i < N; ++i) {
    const ChainJoint& j = chain.joints[static_cast<std::size_t>(i)];
    const double t = static_cast<double>((seed >> (i % 16)) & 0xffu) / 255.0;
    q(i) = j.kind == JointKind::kContinuous ? 6.0 * t - 3.0 : j.lower + t * (j.upper - j.lower);
    if (!std::isfinite(q(i))) q(i) = 0.0;  // an extreme but finite range: the midpoint overflows
  }
  hitflux::algorithms::JointTransforms<double, N> X;
  hitflux::algorithms::joint_transforms(model, q, X);
  Eigen::Matrix<double, N, N> M;
  hitflux::algorithms::mass_matrix(model, X, M);
  HITFLUX_FUZZ_CHECK(M.allFinite(), "mass matrix of the accepted %d-joint chain is not finite", N);
  for (int i = 0; i < N; ++i) {
    HITFLUX_FUZZ_CHECK(M(i, i) > 0.0, "M(%d,%d) = %g is not positive", i, i, M(i, i));
    for (int k = 0; k < i; ++k) {
      HITFLUX_FUZZ_CHECK(M(i, k) == M(k, i), "M is not symmetric at (%d,%d)", i, k);
    }
  }
}

template <int... Ns>
void check_mass_matrix_for(const ChainDescription& chain, unsigned seed,
                           std::integer_sequence<int, Ns...>) {
  const int n = static_cast<int>(chain.joints.size());
  ((n == Ns + 1 ? check_mass_matrix<Ns + 1>(chain, seed) : void()), ...);
}

void check_chain(const ChainDescription& chain, unsigned seed) {
  const std::size_t n = chain.joints.size();
  HITFLUX_FUZZ_CHECK(n >= 1 && n <= static_cast<std::size_t>(hitflux::codegen::kMaxDof),
                     "accepted a chain of %zu joints", n);
  HITFLUX_FUZZ_CHECK(orthonormal(chain.tool_rotation), "tool rotation is not orthonormal");
  HITFLUX_FUZZ_CHECK(chain.tool_translation.allFinite(), "tool translation is not finite");
  for (const ChainJoint& j : chain.joints) {
    const char* name = j.name.c_str();
    HITFLUX_FUZZ_CHECK(orthonormal(j.origin_rotation), "joint '%s' origin is not a rotation", name);
    HITFLUX_FUZZ_CHECK(j.origin_translation.allFinite(), "joint '%s' origin not finite", name);
    HITFLUX_FUZZ_CHECK(j.axis.allFinite() && std::abs(j.axis.norm() - 1.0) < 1e-12,
                       "joint '%s' axis is not a unit vector", name);
    if (j.kind == JointKind::kContinuous) {
      HITFLUX_FUZZ_CHECK(j.lower == -INFINITY && j.upper == INFINITY,
                         "continuous joint '%s' has finite limits", name);
    } else {
      HITFLUX_FUZZ_CHECK(std::isfinite(j.lower) && std::isfinite(j.upper) && j.lower < j.upper,
                         "joint '%s' limits [%g, %g] are not ordered finite values", name, j.lower,
                         j.upper);
    }
    HITFLUX_FUZZ_CHECK(std::isfinite(j.velocity) && j.velocity > 0.0,
                       "joint '%s' velocity limit %g", name, j.velocity);
    HITFLUX_FUZZ_CHECK(std::isfinite(j.effort) && j.effort > 0.0, "joint '%s' effort limit %g",
                       name, j.effort);
    const auto& b = j.inertial;
    HITFLUX_FUZZ_CHECK(std::isfinite(b.mass) && b.mass > 0.0, "link '%s' mass %g",
                       j.child_link.c_str(), b.mass);
    HITFLUX_FUZZ_CHECK(b.com.allFinite(), "link '%s' centre of mass not finite",
                       j.child_link.c_str());
    HITFLUX_FUZZ_CHECK(
        b.inertia.allFinite() && (b.inertia - b.inertia.transpose()).cwiseAbs().maxCoeff() <=
                                     1e-12 * b.inertia.cwiseAbs().maxCoeff(),
        "link '%s' inertia not finite and symmetric", j.child_link.c_str());
    const Eigen::Vector3d moments =
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(b.inertia, Eigen::EigenvaluesOnly)
            .eigenvalues();
    const double tolerance = 1e-9 * moments.cwiseAbs().maxCoeff();
    HITFLUX_FUZZ_CHECK(moments.minCoeff() > -tolerance,
                       "link '%s' lumped inertia has principal moment %g", j.child_link.c_str(),
                       moments.minCoeff());
    HITFLUX_FUZZ_CHECK(moments(0) + moments(1) >= moments(2) - tolerance,
                       "link '%s' lumped inertia violates the triangle inequality (%g %g %g)",
                       j.child_link.c_str(), moments(0), moments(1), moments(2));
  }
  check_mass_matrix_for(chain, seed, std::make_integer_sequence<int, hitflux::codegen::kMaxDof>{});
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::size_t end_of_line = text.find('\n');
  const std::string header = text.substr(0, end_of_line);
  const std::string urdf = end_of_line == std::string::npos ? "" : text.substr(end_of_line + 1);
  const std::size_t space = header.find(' ');
  hitflux::codegen::ChainOptions options;
  options.base_link = header.substr(0, space);
  options.tip_link = space == std::string::npos ? "" : header.substr(space + 1);
  unsigned seed = 0;
  for (const unsigned char c : urdf) seed = seed * 31u + c;
  try {
    const ChainDescription chain =
        hitflux::codegen::load_chain_from_text(urdf, "fuzz.urdf", options);
    check_chain(chain, seed);
  } catch (const hitflux::codegen::ModelError& error) {
    HITFLUX_FUZZ_CHECK(std::strlen(error.what()) > 0, "ModelError without a message");
  }
  return 0;
}
