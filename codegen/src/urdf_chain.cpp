// URDF front end: parses a URDF with urdfdom, validates everything the
// generated model depends on, merges fixed joints and lumps rigidly attached
// inertials into the moving links of the chain from a base link to a tip link.
//
// Observed urdfdom 3.0 behaviour this code relies on or compensates for:
//  - a link that is the child of two joints is accepted silently (the last
//    joint wins as its parent); a closed cycle with no root is rejected with
//    "No root link found" (naming nothing) and leaks memory; so the XML is
//    scanned for loops here before urdfdom sees it;
//  - a malformed <inertial> (missing <mass> or <inertia>, an unparsable
//    number) is logged as an error but the model is still returned with a
//    partly filled inertial, so any error-level log message counts as failure;
//  - numbers are read with a classic-locale stream, which rejects "nan",
//    "inf" and out-of-range values; the std::isfinite checks below are a
//    second line of defence;
//  - the joint axis is stored as written (neither normalised nor checked);
//    a missing <axis> becomes (1, 0, 0);
//  - revolute and prismatic joints without <limit>, and <limit> without
//    velocity or effort, are rejected by urdfdom; continuous joints without
//    <limit> are accepted (and rejected here); a missing lower or upper
//    attribute defaults to 0.
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "chain_description.hpp"
#include "sha256.hpp"
#include "urdf_chain_internal.hpp"
#include "urdf_console_capture.hpp"
#include "urdf_rigid_body.hpp"

namespace hitflux::codegen {
namespace {

constexpr double kAxisNormTolerance = 1e-6;
/// URDF rotations are usually written with 9 to 12 digits of pi/2
/// (1.570796327, 1.57079632679), which leaves rotation entries like 3e-10
/// where the rotation is meant to have exact zeros. Entries of a rotation row
/// (or of a joint axis) within this of 0 are snapped to 0, and a lone remaining
/// entry to +-1: angles within about 1e-8 of a multiple of pi/2 become exact
/// multiples (each entry moves by at most 1e-8), and the symbolic scalar sees
/// the structural zeros, which removes about a fifth of such robots' operations.
constexpr double kRotationSnap = 1e-8;
/// A snapped rotation is kept only if |R^T R - I| stays within this (entrywise).
constexpr double kSnappedRotationTolerance = 1e-12;
constexpr double kTriangleRelativeTolerance = 1e-9;
/// A tensor whose smallest principal moment is below this fraction of the
/// largest one is treated as singular (not positive definite).
constexpr double kSingularInertiaRatio = 1e-12;

/// Shortest decimal text that reads back as the same double.
std::string format_number(double value) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

/// 12 significant digits: enough to show any violation the checks detect,
/// without the last-bit noise of an eigen-decomposition.
std::string format_moment(double value) {
  char buffer[64];
  const auto result =
      std::to_chars(buffer, buffer + sizeof(buffer), value, std::chars_format::general, 12);
  return std::string(buffer, result.ptr);
}

std::string format_vector(double x, double y, double z) {
  std::string text = "(";
  text += format_number(x);
  text += ", ";
  text += format_number(y);
  text += ", ";
  text += format_number(z);
  text += ")";
  return text;
}

std::string single_quoted(const std::string& name) { return "'" + name + "'"; }

[[noreturn]] void fail(const std::string& message) { throw ModelError(message); }

std::string joint_type_name(const urdf::Joint& joint) {
  switch (joint.type) {
    case urdf::Joint::REVOLUTE:
      return "revolute";
    case urdf::Joint::CONTINUOUS:
      return "continuous";
    case urdf::Joint::PRISMATIC:
      return "prismatic";
    case urdf::Joint::FLOATING:
      return "floating";
    case urdf::Joint::PLANAR:
      return "planar";
    case urdf::Joint::FIXED:
      return "fixed";
    case urdf::Joint::UNKNOWN:
      break;
  }
  return "unknown";
}

bool is_movable(const urdf::Joint& joint) {
  return joint.type == urdf::Joint::REVOLUTE || joint.type == urdf::Joint::CONTINUOUS ||
         joint.type == urdf::Joint::PRISMATIC;
}

/// Largest magnitude accepted for any length (m), mass (kg), inertia (kg m^2),
/// joint limit, velocity or effort; smallest accepted mass (kg) and principal
/// moment of inertia (kg m^2). Finite values beyond them are not a robot, and
/// they overflow or underflow the double arithmetic of M(q) (found by
/// fuzz_urdf_front_end: a joint origin at 1e308 m gave a non-finite M).
constexpr double kMaxMagnitude = 1e6;
constexpr double kMinMass = 1e-9;
constexpr double kMinMoment = 1e-24;

bool beyond_magnitude(const urdf::Vector3& v) {
  return std::fabs(v.x) > kMaxMagnitude || std::fabs(v.y) > kMaxMagnitude ||
         std::fabs(v.z) > kMaxMagnitude;
}

bool is_finite(const urdf::Vector3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

bool is_finite(const urdf::Pose& pose) {
  const urdf::Rotation& r = pose.rotation;
  return is_finite(pose.position) && std::isfinite(r.x) && std::isfinite(r.y) &&
         std::isfinite(r.z) && std::isfinite(r.w);
}

/// Sets the entries of a unit vector or of a row of a rotation that lie
/// within kRotationSnap of 0 to 0, and a lone remaining entry to +-1; logs
/// each changed value as "<what> <index>: <before> -> <after>".
template <typename Entries>
void snap_unit_entries(Entries&& entries, const std::string& what,
                       const std::function<std::string(Eigen::Index)>& index,
                       std::vector<std::string>& log) {
  auto set = [&](Eigen::Index k, double value) {
    if (entries(k) == value) return;
    log.push_back(what + " " + index(k) + ": " + format_number(entries(k)) + " -> " +
                  format_number(value));
    entries(k) = value;
  };
  Eigen::Index nonzero = 0, last = -1;
  for (Eigen::Index k = 0; k < entries.size(); ++k) {
    if (std::abs(entries(k)) <= kRotationSnap) set(k, 0.0);
    if (entries(k) != 0.0) {
      ++nonzero;
      last = k;
    }
  }
  if (nonzero == 1) set(last, entries(last) > 0.0 ? 1.0 : -1.0);
}

/// The rotation with its rows snapped (snap_unit_entries), when the snapped
/// matrix is still a rotation to kSnappedRotationTolerance; otherwise the
/// rotation as it is, and nothing logged. Entries near 0 left by an angle near
/// a multiple of pi/2 snap consistently; a small angle mixed with generic ones
/// (rpy "0.3 5e-9 0.7") also leaves small terms inside the O(1) entries, so
/// zeroing its small entries alone would leave a matrix that is no rotation.
Eigen::Matrix3d snapped_rotation(const Eigen::Matrix3d& rotation, const std::string& what,
                                 std::vector<std::string>& log) {
  Eigen::Matrix3d snapped = rotation;
  std::vector<std::string> changes;
  for (Eigen::Index r = 0; r < 3; ++r) {
    snap_unit_entries(
        snapped.row(r), what,
        [r](Eigen::Index c) { return "(" + std::to_string(r) + ", " + std::to_string(c) + ")"; },
        changes);
  }
  const double orthonormality_error =
      (snapped.transpose() * snapped - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (!(orthonormality_error <= kSnappedRotationTolerance) || snapped.determinant() <= 0.0) {
    return rotation;
  }
  log.insert(log.end(), changes.begin(), changes.end());
  return snapped;
}

RigidTransform to_transform(const urdf::Pose& pose, const std::string& what,
                            std::vector<std::string>& log) {
  const urdf::Rotation& r = pose.rotation;
  RigidTransform transform;
  transform.rotation = snapped_rotation(
      Eigen::Quaterniond(r.w, r.x, r.y, r.z).normalized().toRotationMatrix(), what, log);
  transform.translation = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  return transform;
}

std::string multiple_parents_message(const std::string& link,
                                     const std::vector<std::string>& joints) {
  std::string list;
  for (const std::string& joint : joints) list += (list.empty() ? "" : ", ") + single_quoted(joint);
  return "link " + single_quoted(link) + " is the child of more than one joint (" + list +
         "): kinematic loops are not supported";
}

/// Mass properties accumulated for one moving link.
struct LumpedBody {
  LumpedInertial inertial;
  bool has_mass = false;

  void add(const LumpedInertial& part) {
    inertial = has_mass ? combine_inertials(inertial, part) : part;
    has_mass = true;
  }
};

class ChainExtractor {
 public:
  ChainExtractor(const urdf::ModelInterface& model, const ChainOptions& options,
                 const std::string& source)
      : model_(model), options_(options), source_(source) {}

  ChainDescription run() {
    check_single_parents();
    const std::vector<const urdf::Joint*> path = joints_from_base_to_tip();
    check_joint_types_and_dof(path);

    ChainDescription chain;
    chain.robot_name = model_.getName();
    chain.base_link = options_.base_link;
    chain.tip_link = options_.tip_link;
    std::vector<LumpedBody> bodies;

    // Pose of the current chain link in the frame of the last moving link (or
    // of the base link before the first movable joint).
    RigidTransform link_in_body;
    for (std::size_t k = 0; k < path.size(); ++k) {
      const urdf::Joint& joint = *path[k];
      check_origin(joint);
      const RigidTransform origin =
          to_transform(joint.parent_to_joint_origin_transform,
                       "joint " + single_quoted(joint.name) + " origin rotation", snapped_);
      if (is_movable(joint)) {
        ChainJoint chain_joint = make_chain_joint(joint, snapped_);
        const RigidTransform joint_in_previous = link_in_body * origin;
        chain_joint.origin_rotation =
            snapped_rotation(joint_in_previous.rotation,
                             "joint " + single_quoted(joint.name) +
                                 " origin rotation after the fixed joints before it",
                             snapped_);
        chain_joint.origin_translation = joint_in_previous.translation;
        chain.joints.push_back(chain_joint);
        bodies.emplace_back();
        link_in_body = RigidTransform{};
      } else {
        link_in_body = link_in_body * origin;
      }
      // Everything rigidly attached to the base before the first movable joint
      // does not move and is left out.
      if (bodies.empty()) continue;
      const urdf::Joint* next_on_chain = k + 1 < path.size() ? path[k + 1] : nullptr;
      lump_rigid_attachments(link(joint.child_link_name), link_in_body, next_on_chain,
                             joint.child_link_name, bodies.back());
    }

    const RigidTransform tool_offset{
        snapped_rotation(rotation_from_rpy(options_.tool_rpy), "tool_rpy rotation", snapped_),
        options_.tool_xyz};
    const RigidTransform tool = link_in_body * tool_offset;
    chain.tool_rotation =
        snapped_rotation(tool.rotation, "tool rotation after the fixed joints before it", snapped_);
    chain.tool_translation = tool.translation;

    for (std::size_t i = 0; i < chain.joints.size(); ++i) {
      if (!bodies[i].has_mass) {
        fail("link " + single_quoted(chain.joints[i].child_link) +
             " has no inertial (mass) but is moved by joint " +
             single_quoted(chain.joints[i].name));
      }
      chain.joints[i].inertial = bodies[i].inertial;
    }
    chain.snapped = snapped_;
    return chain;
  }

 private:
  const urdf::Link& link(const std::string& name) const {
    const urdf::LinkConstSharedPtr found = model_.getLink(name);
    if (!found) fail("link " + single_quoted(name) + " not found in " + single_quoted(source_));
    return *found;
  }

  void check_single_parents() const {
    std::map<std::string, std::vector<std::string>> joints_by_child;
    for (const auto& [name, joint] : model_.joints_) {
      joints_by_child[joint->child_link_name].push_back(name);
    }
    for (const auto& [child, joints] : joints_by_child) {
      if (joints.size() > 1) fail(multiple_parents_message(child, joints));
    }
  }

  std::vector<const urdf::Joint*> joints_from_base_to_tip() const {
    const urdf::LinkConstSharedPtr base = model_.getLink(options_.base_link);
    if (!base) {
      fail("base link " + single_quoted(options_.base_link) + " not found in " +
           single_quoted(source_));
    }
    const urdf::LinkConstSharedPtr tip = model_.getLink(options_.tip_link);
    if (!tip) {
      fail("tip link " + single_quoted(options_.tip_link) + " not found in " +
           single_quoted(source_));
    }

    std::vector<const urdf::Joint*> path;
    std::set<std::string> visited{tip->name};
    const urdf::Link* current = tip.get();
    while (current->name != base->name) {
      const urdf::Joint* parent_joint = current->parent_joint.get();
      if (parent_joint == nullptr) {
        fail("no kinematic chain from base link " + single_quoted(options_.base_link) +
             " to tip link " + single_quoted(options_.tip_link));
      }
      path.push_back(parent_joint);
      current = &link(parent_joint->parent_link_name);
      if (!visited.insert(current->name).second) {
        fail("kinematic loop through link " + single_quoted(current->name) +
             ": it is its own ancestor");
      }
    }
    return {path.rbegin(), path.rend()};
  }

  void check_joint_types_and_dof(const std::vector<const urdf::Joint*>& path) const {
    int dof = 0;
    for (const urdf::Joint* joint : path) {
      if (is_movable(*joint)) {
        ++dof;
      } else if (joint->type != urdf::Joint::FIXED) {
        fail("joint " + single_quoted(joint->name) + " has unsupported type " +
             single_quoted(joint_type_name(*joint)));
      }
    }
    const std::string chain_name = "chain from " + single_quoted(options_.base_link) + " to " +
                                   single_quoted(options_.tip_link);
    if (dof == 0) fail(chain_name + " has no movable joint");
    if (dof > kMaxDof) {
      fail(chain_name + " has " + std::to_string(dof) + " degrees of freedom; at most " +
           std::to_string(kMaxDof) + " are supported");
    }
  }

  static void check_origin(const urdf::Joint& joint) {
    if (!is_finite(joint.parent_to_joint_origin_transform)) {
      fail("joint " + single_quoted(joint.name) + " origin has a non-finite value");
    }
    const urdf::Vector3& p = joint.parent_to_joint_origin_transform.position;
    if (beyond_magnitude(p)) {
      fail("joint " + single_quoted(joint.name) + " origin xyz " + format_vector(p.x, p.y, p.z) +
           " is beyond " + format_number(kMaxMagnitude) + " m");
    }
  }

  static ChainJoint make_chain_joint(const urdf::Joint& joint, std::vector<std::string>& log) {
    const std::string name = single_quoted(joint.name);
    const std::string type = joint_type_name(joint);
    ChainJoint out;
    out.name = joint.name;
    out.child_link = joint.child_link_name;
    out.kind = joint.type == urdf::Joint::PRISMATIC    ? JointKind::kPrismatic
               : joint.type == urdf::Joint::CONTINUOUS ? JointKind::kContinuous
                                                       : JointKind::kRevolute;
    if (joint.mimic) {
      fail("joint " + name + " mimics joint " + single_quoted(joint.mimic->joint_name) +
           "; mimic joints are not supported");
    }

    const urdf::Vector3& axis = joint.axis;
    if (!is_finite(axis)) fail("joint " + name + " axis has a non-finite value");
    const Eigen::Vector3d axis_vector(axis.x, axis.y, axis.z);
    const double norm = axis_vector.norm();
    if (norm == 0.0) fail("joint " + name + " has a zero axis");
    if (std::abs(norm - 1.0) > kAxisNormTolerance) {
      fail("joint " + name + " axis " + format_vector(axis.x, axis.y, axis.z) +
           " is not a unit vector (norm " + format_number(norm) + ")");
    }
    out.axis = axis_vector / norm;
    snap_unit_entries(
        out.axis, "joint " + name + " axis",
        [](Eigen::Index k) { return "(" + std::to_string(k) + ")"; }, log);

    const urdf::JointLimits* limits = joint.limits.get();
    if (limits == nullptr) {
      fail("joint " + name + " (" + type + ") has no <limit>" +
           (out.kind == JointKind::kContinuous ? "; velocity and effort limits are required" : ""));
    }
    if (!std::isfinite(limits->lower) || !std::isfinite(limits->upper) ||
        !std::isfinite(limits->velocity) || !std::isfinite(limits->effort)) {
      fail("joint " + name + " limit has a non-finite value");
    }
    for (const double v : {limits->lower, limits->upper, limits->velocity, limits->effort}) {
      if (std::fabs(v) > kMaxMagnitude) {
        fail("joint " + name + " limit value " + format_number(v) + " is beyond " +
             format_number(kMaxMagnitude));
      }
    }
    if (out.kind == JointKind::kContinuous) {
      out.lower = -std::numeric_limits<double>::infinity();
      out.upper = std::numeric_limits<double>::infinity();
    } else {
      if (limits->lower >= limits->upper) {
        fail("joint " + name + " (" + type + ") lower limit " + format_number(limits->lower) +
             " is not below its upper limit " + format_number(limits->upper));
      }
      out.lower = limits->lower;
      out.upper = limits->upper;
    }
    if (limits->velocity <= 0.0) {
      fail("joint " + name + " has non-positive velocity limit " + format_number(limits->velocity));
    }
    if (limits->effort <= 0.0) {
      fail("joint " + name + " has non-positive effort limit " + format_number(limits->effort));
    }
    out.velocity = limits->velocity;
    out.effort = limits->effort;
    return out;
  }

  /// Mass properties of one URDF link's <inertial>, in that link's frame,
  /// after checking them.
  LumpedInertial link_inertial(const urdf::Link& link) const {
    const urdf::Inertial& in = *link.inertial;
    const std::string name = single_quoted(link.name);
    if (!is_finite(in.origin) || !std::isfinite(in.mass) || !std::isfinite(in.ixx) ||
        !std::isfinite(in.ixy) || !std::isfinite(in.ixz) || !std::isfinite(in.iyy) ||
        !std::isfinite(in.iyz) || !std::isfinite(in.izz)) {
      fail("link " + name + " inertial has a non-finite value");
    }
    if (in.mass <= 0.0) fail("link " + name + " has non-positive mass " + format_number(in.mass));
    if (in.mass < kMinMass || in.mass > kMaxMagnitude) {
      fail("link " + name + " mass " + format_number(in.mass) + " kg is outside [" +
           format_number(kMinMass) + ", " + format_number(kMaxMagnitude) + "] kg");
    }
    if (beyond_magnitude(in.origin.position)) {
      fail("link " + name + " inertial origin is beyond " + format_number(kMaxMagnitude) + " m");
    }
    for (const double v : {in.ixx, in.ixy, in.ixz, in.iyy, in.iyz, in.izz}) {
      if (std::fabs(v) > kMaxMagnitude) {
        fail("link " + name + " inertia entry " + format_number(v) + " is beyond " +
             format_number(kMaxMagnitude) + " kg m^2");
      }
    }

    Eigen::Matrix3d inertia;
    inertia << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
    const Eigen::Vector3d moments = principal_moments(inertia);
    const std::string moments_text = format_moment(moments[0]) + ", " + format_moment(moments[1]) +
                                     ", " + format_moment(moments[2]);
    if (!(moments[0] > 0.0 && moments[0] > kSingularInertiaRatio * moments[2])) {
      fail("link " + name + " inertia is not positive definite: principal moments " + moments_text);
    }
    if (moments[0] < kMinMoment) {
      fail("link " + name + " inertia has a principal moment below " + format_number(kMinMoment) +
           " kg m^2: principal moments " + moments_text);
    }
    if (moments[0] + moments[1] - moments[2] < -kTriangleRelativeTolerance * moments[2]) {
      fail("link " + name + " inertia violates the triangle inequality: principal moments " +
           moments_text);
    }

    LumpedInertial in_inertial_frame;
    in_inertial_frame.mass = in.mass;
    in_inertial_frame.inertia = inertia;
    return express_in_frame(
        in_inertial_frame,
        to_transform(in.origin, "link " + name + " inertial origin rotation", snapped_));
  }

  /// Adds `link`'s inertial (at pose `link_in_body` in the moving link's
  /// frame) and, recursively, everything attached to it through fixed joints
  /// other than `next_on_chain`, to `body`. A movable joint there is a branch.
  void lump_rigid_attachments(const urdf::Link& link, const RigidTransform& link_in_body,
                              const urdf::Joint* next_on_chain, const std::string& chain_link,
                              LumpedBody& body) const {
    if (link.inertial) body.add(express_in_frame(link_inertial(link), link_in_body));
    for (const urdf::JointSharedPtr& joint : link.child_joints) {
      if (joint.get() == next_on_chain) continue;
      if (joint->type != urdf::Joint::FIXED) {
        std::string message = "link " + single_quoted(link.name) + " has movable child joint " +
                              single_quoted(joint->name) + " that is not on the chain from " +
                              single_quoted(options_.base_link) + " to " +
                              single_quoted(options_.tip_link) + " (branching is not supported";
        if (link.name != chain_link) {
          message += "; " + single_quoted(link.name) + " is rigidly attached to chain link " +
                     single_quoted(chain_link);
        }
        fail(message + ")");
      }
      check_origin(*joint);
      lump_rigid_attachments(
          this->link(joint->child_link_name),
          link_in_body * to_transform(joint->parent_to_joint_origin_transform,
                                      "joint " + single_quoted(joint->name) + " origin rotation",
                                      snapped_),
          nullptr, chain_link, body);
    }
  }

  const urdf::ModelInterface& model_;
  const ChainOptions& options_;
  const std::string& source_;
  /// What the rotation snap changed, in the order the chain was walked.
  mutable std::vector<std::string> snapped_;
};

std::string read_file_bytes(const std::string& path) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) {
    fail("cannot open URDF file " + single_quoted(path));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) fail("cannot open URDF file " + single_quoted(path));
  std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  if (in.bad()) fail("cannot read URDF file " + single_quoted(path));
  return bytes;
}

/// Where the text is not UTF-8 (RFC 3629: no overlong forms, surrogates or code
/// points above U+10FFFF) or holds a NUL byte: the offset of the first bad byte,
/// or npos. TinyXML 2.6.2 (under urdfdom) trusts a lead byte's length and reads
/// past the end of the buffer on a truncated sequence (found by
/// fuzz_urdf_front_end), and a NUL would silently end the document early.
std::size_t first_invalid_byte(const std::string& text) {
  const auto* p = reinterpret_cast<const unsigned char*>(text.data());
  const std::size_t n = text.size();
  std::size_t i = 0;
  while (i < n) {
    const unsigned char c = p[i];
    if (c == 0) return i;
    if (c < 0x80) {
      ++i;
      continue;
    }
    std::size_t length = 0;
    unsigned char low = 0x80, high = 0xBF;  // allowed range of the second byte
    if (c >= 0xC2 && c <= 0xDF) {
      length = 2;
    } else if (c >= 0xE0 && c <= 0xEF) {
      length = 3;
      if (c == 0xE0) low = 0xA0;   // overlong
      if (c == 0xED) high = 0x9F;  // surrogates
    } else if (c >= 0xF0 && c <= 0xF4) {
      length = 4;
      if (c == 0xF0) low = 0x90;   // overlong
      if (c == 0xF4) high = 0x8F;  // above U+10FFFF
    } else {
      return i;
    }
    if (n - i < length || p[i + 1] < low || p[i + 1] > high) return i;
    for (std::size_t k = 2; k < length; ++k) {
      if (p[i + k] < 0x80 || p[i + k] > 0xBF) return i;
    }
    i += length;
  }
  return std::string::npos;
}

std::string attribute_or_empty(const TiXmlElement* element, const char* name) {
  if (element == nullptr) return "";
  const char* value = element->Attribute(name);
  return value == nullptr ? "" : value;
}

}  // namespace

void validate_chain_options(const ChainOptions& options) {
  if (options.base_link.empty()) fail("chain option base_link is empty");
  if (options.tip_link.empty()) fail("chain option tip_link is empty");
  const Eigen::Vector3d& xyz = options.tool_xyz;
  if (!xyz.allFinite()) {
    fail("chain option tool_xyz " + format_vector(xyz.x(), xyz.y(), xyz.z()) +
         " has a non-finite value");
  }
  if (xyz.cwiseAbs().maxCoeff() > kMaxMagnitude) {
    fail("chain option tool_xyz " + format_vector(xyz.x(), xyz.y(), xyz.z()) + " is beyond " +
         format_number(kMaxMagnitude) + " m");
  }
  const Eigen::Vector3d& rpy = options.tool_rpy;
  if (!rpy.allFinite()) {
    fail("chain option tool_rpy " + format_vector(rpy.x(), rpy.y(), rpy.z()) +
         " has a non-finite value");
  }
}

ChainDescription extract_chain(const urdf::ModelInterface& model, const ChainOptions& options,
                               const std::string& source) {
  validate_chain_options(options);
  return ChainExtractor(model, options, source).run();
}

std::string describe_kinematic_loops(const std::string& urdf_xml) {
  TiXmlDocument document;
  document.Parse(urdf_xml.c_str());
  const TiXmlElement* robot = document.FirstChildElement("robot");
  if (robot == nullptr) return "";

  struct ParentJoint {
    std::string joint;
    std::string parent_link;
  };
  std::map<std::string, std::vector<std::string>> joints_by_child;
  std::map<std::string, ParentJoint> parent_of;
  for (const TiXmlElement* joint = robot->FirstChildElement("joint"); joint != nullptr;
       joint = joint->NextSiblingElement("joint")) {
    const std::string name = attribute_or_empty(joint, "name");
    const std::string parent = attribute_or_empty(joint->FirstChildElement("parent"), "link");
    const std::string child = attribute_or_empty(joint->FirstChildElement("child"), "link");
    if (child.empty()) continue;
    joints_by_child[child].push_back(name);
    parent_of[child] = {name, parent};
  }
  for (const auto& [child, joints] : joints_by_child) {
    if (joints.size() > 1) return multiple_parents_message(child, joints);
  }

  for (const auto& [start, unused] : parent_of) {
    std::vector<std::string> joints_up;
    std::string current = start;
    std::set<std::string> visited{start};
    for (auto up = parent_of.find(current); up != parent_of.end(); up = parent_of.find(current)) {
      joints_up.push_back(up->second.joint);
      current = up->second.parent_link;
      if (current == start) {
        std::string list;
        for (const std::string& joint : joints_up)
          list += (list.empty() ? "" : ", ") + single_quoted(joint);
        return "kinematic loop: link " + single_quoted(start) +
               " is its own ancestor through joints " + list + "; closed chains are not supported";
      }
      if (!visited.insert(current).second) break;  // a loop further up, found from its own links
    }
  }
  return "";
}

ChainDescription load_chain(const std::string& urdf_path, const ChainOptions& options) {
  validate_chain_options(options);
  return load_chain_from_text(read_file_bytes(urdf_path), urdf_path, options);
}

ChainDescription load_chain_from_text(const std::string& bytes, const std::string& urdf_path,
                                      const ChainOptions& options) {
  validate_chain_options(options);
  const std::size_t bad = first_invalid_byte(bytes);
  if (bad != std::string::npos) {
    const auto line = 1 + std::count(bytes.begin(), bytes.begin() + static_cast<long>(bad), '\n');
    char byte[8];
    std::snprintf(byte, sizeof byte, "0x%02X", static_cast<unsigned char>(bytes[bad]));
    fail(single_quoted(urdf_path) + " is not a valid URDF: " +
         (bytes[bad] == '\0' ? std::string("NUL byte")
                             : std::string("byte ") + byte + " not UTF-8") +
         " at offset " + std::to_string(bad) + " (line " + std::to_string(line) + ")");
  }
  // urdfdom hands some of its messages, which quote the URDF's own names and
  // values, to console_bridge as printf format strings: a '%' there reads
  // arguments that do not exist (found by fuzz_urdf_front_end: a crash inside
  // vsnprintf). Refused before urdfdom sees it.
  const std::size_t percent = bytes.find('%');
  if (percent != std::string::npos) {
    const auto line =
        1 + std::count(bytes.begin(), bytes.begin() + static_cast<long>(percent), '\n');
    fail(single_quoted(urdf_path) + " has a '%' at offset " + std::to_string(percent) + " (line " +
         std::to_string(line) +
         "): urdfdom passes parts of the URDF to printf as format strings, so hitflux-codegen "
         "refuses '%' anywhere in the file (comments included)");
  }

  // Before urdfdom: on a closed cycle it finds no root and leaks the links it
  // has tied together with shared_ptrs.
  const std::string loops = describe_kinematic_loops(bytes);
  if (!loops.empty()) fail(single_quoted(urdf_path) + " is not a valid URDF: " + loops);

  urdf::ModelInterfaceSharedPtr model;
  bool parse_errors = false;
  std::string diagnostics;
  {
    const UrdfConsoleCapture capture;
    try {
      model = urdf::parseURDF(bytes);
    } catch (const std::exception& error) {
      model.reset();
      diagnostics = error.what();
    }
    parse_errors = capture.has_errors();
    const std::string logged = capture.text();
    if (!logged.empty()) diagnostics = logged + (diagnostics.empty() ? "" : "; " + diagnostics);
  }
  if (!model || parse_errors) {
    fail(single_quoted(urdf_path) +
         " is not a valid URDF: " + (diagnostics.empty() ? "rejected by urdfdom" : diagnostics));
  }

  ChainDescription chain = extract_chain(*model, options, urdf_path);
  chain.urdf_sha256 = sha256_hex(bytes);
  return chain;
}

}  // namespace hitflux::codegen
