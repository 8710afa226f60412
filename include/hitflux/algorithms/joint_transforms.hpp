// Joint transforms of a serial chain, written once for any scalar type: double
// at run time and in the tests, the generator's symbolic scalar in codegen/.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <type_traits>

#include "hitflux/chain_model.hpp"
#include "hitflux/sin_cos.hpp"

namespace hitflux::algorithms {

template <typename S>
using Vec3 = Eigen::Matrix<S, 3, 1>;
template <typename S>
using Mat3 = Eigen::Matrix<S, 3, 3>;
template <typename S, int N>
using VecN = Eigen::Matrix<S, N, 1>;

template <typename S>
Mat3<S> constant_rotation(const std::array<double, 9>& r) {
  Mat3<S> out;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      out(i, j) = S(r[3 * static_cast<std::size_t>(i) + static_cast<std::size_t>(j)]);
    }
  }
  return out;
}

template <typename S>
Vec3<S> constant_vector(const std::array<double, 3>& v) {
  return Vec3<S>(S(v[0]), S(v[1]), S(v[2]));
}

/// Skew-symmetric matrix [v]x such that [v]x w = v x w.
template <typename S>
Mat3<S> skew(const Vec3<S>& v) {
  Mat3<S> out;
  out << S(0), -v.z(), v.y(), v.z(), S(0), -v.x(), -v.y(), v.x(), S(0);
  return out;
}

/// Rotation by angle theta (given as c = cos theta, s = sin theta) about a
/// constant unit axis. Principal axes get the elementary matrix so that a
/// symbolic scalar sees exact zeros and ones; other axes use Rodrigues'
/// formula c I + s [a]x + (1 - c) a a^T.
template <typename S>
Mat3<S> axis_rotation(const std::array<double, 3>& axis, const S& c, const S& s) {
  for (int k = 0; k < 3; ++k) {
    const auto i = static_cast<std::size_t>(k);
    const auto j = static_cast<std::size_t>((k + 1) % 3);
    const auto l = static_cast<std::size_t>((k + 2) % 3);
    if ((axis[i] == 1.0 || axis[i] == -1.0) && axis[j] == 0.0 && axis[l] == 0.0) {
      const S sk = axis[i] > 0 ? s : S(-s);
      Mat3<S> r = Mat3<S>::Zero();
      r(k, k) = S(1);
      r(static_cast<int>(j), static_cast<int>(j)) = c;
      r(static_cast<int>(l), static_cast<int>(l)) = c;
      r(static_cast<int>(l), static_cast<int>(j)) = sk;
      r(static_cast<int>(j), static_cast<int>(l)) = S(-sk);
      return r;
    }
  }
  const Vec3<S> a = constant_vector<S>(axis);
  const S one_minus_c = S(1) - c;
  return c * Mat3<S>::Identity() + s * skew<S>(a) + one_minus_c * (a * a.transpose());
}

/// Parent-to-child transforms of every joint at q: a point x_i in link i's
/// frame is rotation[i] * x_i + translation[i] in link i-1's frame (the base
/// frame for i = 0).
template <typename S, int N>
struct JointTransforms {
  std::array<Mat3<S>, N> rotation;
  std::array<Vec3<S>, N> translation;
};

/// cos q_i and sin q_i of every joint (N x 2, columns [cos, sin]); (1, 0) for
/// prismatic joints, whose transform does not use them.
template <typename S, int N>
using JointTrig = Eigen::Matrix<S, N, 2>;

/// Fills X with the N joint transforms at configuration q (N), given trig =
/// [cos q, sin q] of the revolute joints.
template <typename S, int N>
void joint_transforms(const ChainModel<N>& chain, const VecN<S, N>& q, const JointTrig<S, N>& trig,
                      JointTransforms<S, N>& X) {
  for (int i = 0; i < N; ++i) {
    const JointData& joint = chain.joints[static_cast<std::size_t>(i)];
    const Mat3<S> origin_rotation = constant_rotation<S>(joint.origin.rotation);
    const Vec3<S> origin_translation = constant_vector<S>(joint.origin.translation);
    auto& R = X.rotation[static_cast<std::size_t>(i)];
    auto& p = X.translation[static_cast<std::size_t>(i)];
    if (joint.type == JointType::kRevolute) {
      R = origin_rotation * axis_rotation<S>(joint.axis, trig(i, 0), trig(i, 1));
      p = origin_translation;
    } else {
      R = origin_rotation;
      p = origin_translation + origin_rotation * (constant_vector<S>(joint.axis) * q(i));
    }
  }
}

/// [cos q, sin q] for joint_transforms; each revolute joint's sine and cosine
/// are evaluated once.
template <typename S, int N>
JointTrig<S, N> joint_trig(const ChainModel<N>& chain, const VecN<S, N>& q) {
  using std::cos;
  using std::sin;
  JointTrig<S, N> trig;
  if constexpr (std::is_same_v<S, double>) {
    // The generated models' trigonometry, so that both give the same bits.
    const SinCos<N> sc = sin_cos(q);
    for (int i = 0; i < N; ++i) {
      const bool revolute = chain.joints[static_cast<std::size_t>(i)].type == JointType::kRevolute;
      trig(i, 0) = revolute ? sc.cos[static_cast<std::size_t>(i)] : 1.0;
      trig(i, 1) = revolute ? sc.sin[static_cast<std::size_t>(i)] : 0.0;
    }
    return trig;
  }
  for (int i = 0; i < N; ++i) {
    const bool revolute = chain.joints[static_cast<std::size_t>(i)].type == JointType::kRevolute;
    trig(i, 0) = revolute ? S(cos(q(i))) : S(1);
    trig(i, 1) = revolute ? S(sin(q(i))) : S(0);
  }
  return trig;
}

/// Fills X with the N joint transforms at configuration q (N).
template <typename S, int N>
void joint_transforms(const ChainModel<N>& chain, const VecN<S, N>& q, JointTransforms<S, N>& X) {
  joint_transforms(chain, q, joint_trig(chain, q), X);
}

}  // namespace hitflux::algorithms
