// Robot chain as the generator sees it: the movable joints from a base link to a
// tip link, with every fixed joint merged and every rigidly attached inertial
// lumped into the moving link that carries it. Produced by the URDF front end
// (urdf_chain.cpp), consumed by the emitter. Generator-side only (heap allowed).
#pragma once

#include <Eigen/Core>
#include <stdexcept>
#include <string>
#include <vector>

namespace hitflux::codegen {

/// Mass properties of one moving link, expressed in that link's frame (the
/// frame of the joint that moves it).
struct LumpedInertial {
  double mass = 0.0;                                  ///< kg, > 0
  Eigen::Vector3d com = Eigen::Vector3d::Zero();      ///< m, centre of mass in the link frame
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  ///< kg m^2, about the com, link-frame axes
};

enum class JointKind { kRevolute, kContinuous, kPrismatic };

/// One movable joint of the chain and the link it moves.
struct ChainJoint {
  std::string name;        ///< URDF joint name
  std::string child_link;  ///< URDF name of the moving link (the joint's child)
  JointKind kind = JointKind::kRevolute;
  /// Fixed transform from the previous moving link's frame (or the base link's
  /// frame for the first joint), with any fixed joints in between composed in,
  /// to this joint's frame at q = 0.
  Eigen::Matrix3d origin_rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d origin_translation = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  ///< unit vector in the joint frame
  double lower = 0.0;                               ///< rad or m; -inf for continuous joints
  double upper = 0.0;                               ///< rad or m; +inf for continuous joints
  double velocity = 0.0;                            ///< rad/s or m/s, > 0
  double effort = 0.0;                              ///< N m or N, > 0
  LumpedInertial inertial;  ///< of the child link plus everything fixed to it
};

/// A validated serial chain.
struct ChainDescription {
  std::string robot_name;  ///< URDF <robot name>
  std::string base_link;
  std::string tip_link;
  std::vector<ChainJoint> joints;  ///< base to tip, 1..12 entries
  /// Transform from the last moving link's frame to the tool frame (tip link
  /// frame composed with the fixed joints after the last movable joint and the
  /// tool offset).
  Eigen::Matrix3d tool_rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d tool_translation = Eigen::Vector3d::Zero();
  std::string urdf_sha256;  ///< lower-case hex SHA-256 of the URDF file's bytes
  /// Each rotation entry and axis component the front end snapped to 0 or +-1
  /// (within 1e-8, see urdf_chain.cpp), as "<where> <index>: <before> -> <after>",
  /// in the order the chain was walked from base to tip.
  std::vector<std::string> snapped;
};

/// What to extract from the URDF.
struct ChainOptions {
  std::string base_link;
  std::string tip_link;
  Eigen::Vector3d tool_xyz = Eigen::Vector3d::Zero();  ///< m, in the tip link frame
  Eigen::Vector3d tool_rpy = Eigen::Vector3d::Zero();  ///< rad, URDF roll-pitch-yaw convention
};

/// Thrown for any URDF or option the generator cannot turn into a model. The
/// message names the offending file, link, joint or option and the value.
class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline constexpr int kMaxDof = 12;

/// Parses and validates a URDF with urdfdom and extracts the chain from
/// options.base_link to options.tip_link. Throws ModelError on any problem.
ChainDescription load_chain(const std::string& urdf_path, const ChainOptions& options);

/// As load_chain, on the URDF's bytes already in memory; `urdf_path` is only
/// quoted in messages. The fuzz target of the front end (test/fuzz) enters here.
ChainDescription load_chain_from_text(const std::string& urdf_xml, const std::string& urdf_path,
                                      const ChainOptions& options);

}  // namespace hitflux::codegen
