// Constant description of a serial chain with kDof movable joints: joint frames,
// axes, lumped link inertials, limits and names. The generator emits one as a
// constexpr object per robot (generated/<robot>/<robot>.hpp), so the runtime,
// the simulator and the tests can rebuild the robot without a URDF parser.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

namespace hitflux {

enum class JointType : std::uint8_t {
  kRevolute,   ///< rotation about the joint axis, q in rad
  kPrismatic,  ///< translation along the joint axis, q in m
};

/// A rigid transform stored as data: x_parent = rotation * x_child + translation.
struct FrameData {
  std::array<double, 9> rotation{1, 0, 0, 0, 1, 0, 0, 0, 1};  ///< row-major 3 x 3
  std::array<double, 3> translation{0, 0, 0};                 ///< m
};

/// One movable joint and the (lumped) link it moves.
struct JointData {
  std::string_view name;        ///< URDF joint name
  std::string_view child_link;  ///< URDF name of the moving link
  JointType type = JointType::kRevolute;
  FrameData origin;                     ///< previous moving link frame -> joint frame at q = 0
  std::array<double, 3> axis{0, 0, 1};  ///< unit, joint frame
  double lower = 0.0;                   ///< position limit, rad or m (-inf: none)
  double upper = 0.0;                   ///< position limit, rad or m (+inf: none)
  double velocity = 0.0;                ///< |qd| limit, rad/s or m/s
  double effort = 0.0;                  ///< |tau| limit, N m or N
  double mass = 0.0;                    ///< kg, link plus everything fixed to it
  std::array<double, 3> com{0, 0, 0};   ///< m, centre of mass in the joint frame
  /// kg m^2, inertia about the com in joint-frame axes: xx, xy, xz, yy, yz, zz.
  std::array<double, 6> inertia{0, 0, 0, 0, 0, 0};
};

/// Serial chain: joints[0] is attached to the base, the tool frame to joints[N-1].
template <int N>
struct ChainModel {
  static_assert(N >= 1 && N <= 12, "hitflux supports 1 to 12 degrees of freedom");
  static constexpr int kDof = N;
  std::array<JointData, N> joints{};
  FrameData tool{};                            ///< last moving link frame -> tool frame
  std::array<double, 3> gravity{0, 0, -9.81};  ///< m/s^2, base frame
};

}  // namespace hitflux
