// Tests of the URDF front end: SHA-256, the codegen config reader, rejection of
// malformed URDFs (test/urdf/bad), fixed-joint merging and inertial lumping
// against a hand computation (test/urdf/good_lumping.urdf), and the robot
// descriptions in codegen/robots.
#include <console_bridge/console.h>
#include <doctest/doctest.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "chain_description.hpp"
#include "codegen_config.hpp"
#include "emit.hpp"
#include "sha256.hpp"
#include "urdf_chain_internal.hpp"
#include "urdf_rigid_body.hpp"

#ifndef HITFLUX_TEST_DATA_DIR
#error "HITFLUX_TEST_DATA_DIR must be defined by the build (path of the test directory)"
#endif
#ifndef HITFLUX_ROBOTS_DIR
#error "HITFLUX_ROBOTS_DIR must be defined by the build (path of codegen/robots)"
#endif

namespace {

using hitflux::codegen::ChainDescription;
using hitflux::codegen::ChainJoint;
using hitflux::codegen::ChainOptions;
using hitflux::codegen::CodegenConfig;
using hitflux::codegen::JointKind;
using hitflux::codegen::load_chain;
using hitflux::codegen::ModelError;

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// rpy angles of 90 deg go through urdfdom's quaternion: exact to a few ulps.
constexpr double kTight = 1e-12;

std::string bad_fixture(const std::string& file) {
  return std::string(HITFLUX_TEST_DATA_DIR "/urdf/bad/") + file;
}

std::string robot_file(const std::string& file) {
  return std::string(HITFLUX_ROBOTS_DIR "/") + file;
}

std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  REQUIRE(in.good());
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

ChainOptions chain_options(const std::string& base, const std::string& tip) {
  ChainOptions options;
  options.base_link = base;
  options.tip_link = tip;
  return options;
}

/// load_chain_from_text's message for `bytes` as "x.urdf" from 'base' to 'tip', or "accepted".
std::string text_error(const std::string& bytes) {
  try {
    static_cast<void>(
        hitflux::codegen::load_chain_from_text(bytes, "x.urdf", chain_options("base", "tip")));
  } catch (const ModelError& e) {
    return std::string(e.what());
  }
  return "accepted";
}

/// The ModelError message of loading `path` (the test fails if nothing is thrown).
std::string load_error(const std::string& path, const ChainOptions& options) {
  try {
    load_chain(path, options);
  } catch (const ModelError& error) {
    return error.what();
  }
  FAIL("load_chain('" << path << "') did not throw ModelError");
  return "";
}

std::string load_error(const std::string& fixture, const std::string& base = "base",
                       const std::string& tip = "link2") {
  return load_error(bad_fixture(fixture), chain_options(base, tip));
}

void check_contains(const std::string& message, const std::vector<std::string>& parts) {
  for (const std::string& part : parts) {
    INFO("message: ", message);
    INFO("expected to contain: ", part);
    CHECK(message.find(part) != std::string::npos);
  }
}

void check_near(const Eigen::MatrixXd& actual, const Eigen::MatrixXd& expected,
                double tolerance = kTight) {
  INFO("actual:\n", actual);
  INFO("expected:\n", expected);
  REQUIRE(actual.rows() == expected.rows());
  REQUIRE(actual.cols() == expected.cols());
  CHECK((actual - expected).cwiseAbs().maxCoeff() <= tolerance);
}

Eigen::Matrix3d rot_x(double angle) {
  return Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitX()).toRotationMatrix();
}
Eigen::Matrix3d rot_y(double angle) {
  return Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitY()).toRotationMatrix();
}
Eigen::Matrix3d rot_z(double angle) {
  return Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

double total_lumped_mass(const ChainDescription& chain) {
  double mass = 0.0;
  for (const ChainJoint& joint : chain.joints) mass += joint.inertial.mass;
  return mass;
}

double deg(double degrees) { return degrees * kPi / 180.0; }

/// A scratch directory for config files, removed at the end of the test.
class ScratchDir {
 public:
  ScratchDir() {
    path_ = std::filesystem::temp_directory_path() /
            ("hitflux_test_config_" + std::to_string(std::random_device{}()));
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;

  std::string write(const std::string& name, const std::string& text) const {
    const std::string file = (path_ / name).string();
    std::ofstream(file) << text;
    return file;
  }

 private:
  std::filesystem::path path_;
};

}  // namespace

// ---------------------------------------------------------------- SHA-256

TEST_CASE("sha256_hex matches the FIPS 180 test vectors") {
  using hitflux::codegen::sha256_hex;
  CHECK(sha256_hex("abc") == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  CHECK(sha256_hex("") == "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  CHECK(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq") ==
        "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  CHECK(sha256_hex("abcdefghbcdefghicdefghijdefghijkefghijklfghijklmghijklmnhijklmnoijklmnopjklmnop"
                   "qklmnopqrlmnopqrsmnopqrstnopqrstu") ==
        "cf5b16a778af8380036ce59e7b0492370b249b11e8f07a51afac45037afee9d1");
  CHECK(sha256_hex(std::string(1000000, 'a')) ==
        "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST_CASE("sha256_hex pads correctly around the block boundary") {
  // Reference digests from GNU coreutils sha256sum.
  using hitflux::codegen::sha256_hex;
  CHECK(sha256_hex(std::string(55, 'a')) ==
        "9f4390f8d30c2dd92ec9f095b65e2b9ae9b0a925a5258e241c9f1e910f734318");
  CHECK(sha256_hex(std::string(56, 'a')) ==
        "b35439a4ac6f0948b6d6f9e3c6af0f5f590ce20f1bde7090ef7970686ec6738a");
  CHECK(sha256_hex(std::string(64, 'a')) ==
        "ffe054fe7ae0cb6dc65c3af9b61d5209f439851db43d0ba5997337df154668eb");
}

// ---------------------------------------------------------------- config reader

TEST_CASE("read_codegen_config reads keys, comments and defaults") {
  const ScratchDir dir;
  const std::string path = dir.write("arm.codegen",
                                     "# an arm\n"
                                     "\n"
                                     "name = my_arm   # trailing comment\n"
                                     "  base=world\n"
                                     "tip = tool0\n"
                                     "tool_xyz = 0.1 -2e-3 +3\n");
  const CodegenConfig config = hitflux::codegen::read_codegen_config(path);
  CHECK(config.name == "my_arm");
  CHECK(config.cpp_namespace == "hitflux::robots::my_arm");
  CHECK(config.chain.base_link == "world");
  CHECK(config.chain.tip_link == "tool0");
  check_near(config.chain.tool_xyz, Eigen::Vector3d(0.1, -0.002, 3.0), 0.0);
  check_near(config.chain.tool_rpy, Eigen::Vector3d::Zero(), 0.0);

  const std::string with_namespace = dir.write("ns.codegen",
                                               "name = a\nbase = b\ntip = c\n"
                                               "namespace = lab::arms::a_v2\n"
                                               "tool_rpy = 0 0 1.5\n");
  const CodegenConfig explicit_ns = hitflux::codegen::read_codegen_config(with_namespace);
  CHECK(explicit_ns.cpp_namespace == "lab::arms::a_v2");
  check_near(explicit_ns.chain.tool_rpy, Eigen::Vector3d(0, 0, 1.5), 0.0);
}

TEST_CASE("read_codegen_config rejects an unknown key") {
  const ScratchDir dir;
  const std::string path = dir.write("c.codegen", "name = a\nbase = b\ncolour = red\ntip = c\n");
  CHECK_THROWS_WITH_AS(hitflux::codegen::read_codegen_config(path),
                       ("config '" + path + "' line 3: unknown key 'colour'").c_str(), ModelError);
}

TEST_CASE("read_codegen_config rejects a duplicate key") {
  const ScratchDir dir;
  const std::string path = dir.write("c.codegen", "name = a\nbase = b\ntip = c\nbase = d\n");
  try {
    hitflux::codegen::read_codegen_config(path);
    FAIL("no ModelError");
  } catch (const ModelError& error) {
    check_contains(error.what(),
                   {"config '" + path + "' line 4:", "duplicate key 'base'", "line 2"});
  }
}

TEST_CASE("read_codegen_config rejects a malformed number") {
  const ScratchDir dir;
  const std::string path =
      dir.write("c.codegen", "name = a\nbase = b\ntip = c\ntool_xyz = 0 0.1x 0\n");
  CHECK_THROWS_WITH_AS(
      hitflux::codegen::read_codegen_config(path),
      ("config '" + path + "' line 4: malformed number '0.1x' in tool_xyz").c_str(), ModelError);

  const std::string nan_path =
      dir.write("n.codegen", "name = a\nbase = b\ntip = c\ntool_rpy = 0 nan 0\n");
  CHECK_THROWS_WITH_AS(
      hitflux::codegen::read_codegen_config(nan_path),
      ("config '" + nan_path + "' line 4: malformed number 'nan' in tool_rpy").c_str(), ModelError);

  const std::string short_path =
      dir.write("s.codegen", "name = a\nbase = b\ntip = c\ntool_xyz = 1 2\n");
  CHECK_THROWS_WITH_AS(
      hitflux::codegen::read_codegen_config(short_path),
      ("config '" + short_path + "' line 4: tool_xyz needs 3 numbers, got 2").c_str(), ModelError);
}

TEST_CASE("read_codegen_config rejects a missing tip") {
  const ScratchDir dir;
  const std::string path = dir.write("c.codegen", "name = a\nbase = b\n");
  try {
    hitflux::codegen::read_codegen_config(path);
    FAIL("no ModelError");
  } catch (const ModelError& error) {
    check_contains(error.what(), {"config '" + path + "'", "missing required key 'tip'"});
  }
}

TEST_CASE("read_codegen_config rejects names that are not C++ identifiers") {
  const ScratchDir dir;
  const std::string path = dir.write("c.codegen", "name = 7dof-arm\nbase = b\ntip = c\n");
  CHECK_THROWS_WITH_AS(
      hitflux::codegen::read_codegen_config(path),
      ("config '" + path + "' line 1: name '7dof-arm' is not a C++ identifier").c_str(),
      ModelError);
  const std::string keyword = dir.write("k.codegen", "name = class\nbase = b\ntip = c\n");
  CHECK_THROWS_AS(hitflux::codegen::read_codegen_config(keyword), ModelError);
  const std::string bad_ns =
      dir.write("n.codegen", "name = a\nbase = b\ntip = c\nnamespace = a::\n");
  CHECK_THROWS_AS(hitflux::codegen::read_codegen_config(bad_ns), ModelError);
  const std::string no_equals = dir.write("e.codegen", "name a\n");
  CHECK_THROWS_WITH_AS(hitflux::codegen::read_codegen_config(no_equals),
                       ("config '" + no_equals + "' line 1: expected 'key = value'").c_str(),
                       ModelError);
  CHECK_THROWS_AS(hitflux::codegen::read_codegen_config(bad_fixture("no_such.codegen")),
                  ModelError);
}

// ---------------------------------------------------------------- malformed URDFs

TEST_CASE("missing URDF file") {
  const std::string path = bad_fixture("does_not_exist.urdf");
  CHECK(load_error(path, chain_options("base", "link2")) == "cannot open URDF file '" + path + "'");
}

TEST_CASE("URDF that is not XML") {
  const std::string message = load_error("not_xml.urdf", "base", "link1");
  const std::string path = bad_fixture("not_xml.urdf");
  check_contains(message, {"'" + path + "' is not a valid URDF: ", "Error document empty"});
}

TEST_CASE("URDF bytes that are not UTF-8, or hold a NUL, are refused before any XML parser") {
  // A truncated 4-byte sequence at the end made TinyXML 2.6.2 read past the buffer
  // (found by fuzz_urdf_front_end); a NUL would end the document early.
  const std::string good = file_bytes(bad_fixture("../good_lumping.urdf"));
  CHECK(text_error(good + "<!-- \xF4") ==
        "'x.urdf' is not a valid URDF: byte 0xF4 not UTF-8 at offset " +
            std::to_string(good.size() + 5) + " (line " +
            std::to_string(1 + std::count(good.begin(), good.end(), '\n')) + ")");
  CHECK(text_error("<robot name=\"r\">\n\xC0\xAF</robot>") ==
        "'x.urdf' is not a valid URDF: byte 0xC0 not UTF-8 at offset 17 (line 2)");  // overlong
  CHECK(text_error("<robot>\xED\xA0\x80</robot>").find("byte 0xED not UTF-8 at offset 7") !=
        std::string::npos);  // a surrogate
  CHECK(text_error(std::string("<robot>\0</robot>", 16)) ==
        "'x.urdf' is not a valid URDF: NUL byte at offset 7 (line 1)");
  // Well-formed multi-byte text gets past the check (to urdfdom's own error here).
  CHECK(text_error("<robot name=\"\xC3\xA9\xE2\x82\xAC\xF0\x9F\x98\x80\"/>").find("UTF-8") ==
        std::string::npos);
}

TEST_CASE("finite values beyond a robot's magnitudes are refused, naming joint or link") {
  // A joint origin at 1e308 m gave a non-finite M(q) (found by fuzz_urdf_front_end).
  const auto urdf = [](const std::string& origin, const std::string& mass) {
    return "<robot name=\"r\"><link name=\"base\"/>"
           "<link name=\"tip\"><inertial><mass value=\"" +
           mass +
           "\"/><inertia ixx=\"0.1\" ixy=\"0\" ixz=\"0\" iyy=\"0.1\" iyz=\"0\" izz=\"0.1\"/>"
           "</inertial></link><joint name=\"j1\" type=\"revolute\"><parent link=\"base\"/>"
           "<child link=\"tip\"/><origin xyz=\"" +
           origin +
           "\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" velocity=\"1\" "
           "effort=\"1\"/></joint></robot>";
  };
  CHECK(text_error(urdf("0 0 0.1", "1")) == "accepted");
  check_contains(text_error(urdf("1e308 0.081 0", "1")),
                 {"joint 'j1' origin xyz", "is beyond 1e+06 m"});
  check_contains(text_error(urdf("0 0 0.1", "1e7")), {"link 'tip' mass", "is outside"});
  check_contains(text_error(urdf("0 0 0.1", "1e-12")), {"link 'tip' mass", "is outside"});
}

TEST_CASE("no chain from base to tip") {
  check_contains(load_error("no_chain.urdf", "link1", "link2"),
                 {"no kinematic chain from base link 'link1' to tip link 'link2'"});
}

TEST_CASE("kinematic loop: a link with two parent joints") {
  const std::vector<std::string> expected = {"link 'link3' is the child of more than one joint",
                                             "'joint3'", "'joint4'",
                                             "kinematic loops are not supported"};
  // Caught by the XML scan in load_chain...
  check_contains(load_error("loop.urdf", "base", "link3"), expected);
  // ...and by the model check, since urdfdom itself accepts the file (the last
  // joint silently becomes the parent of link3).
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(file_bytes(bad_fixture("loop.urdf")));
  REQUIRE(model);
  try {
    hitflux::codegen::extract_chain(*model, chain_options("base", "link3"), "loop.urdf");
    FAIL("no ModelError");
  } catch (const ModelError& error) {
    check_contains(error.what(), expected);
  }
}

TEST_CASE("kinematic loop closing back onto the base") {
  // urdfdom would only say "No root link found"; the XML scan names the loop.
  check_contains(load_error("loop_no_root.urdf", "base", "link2"),
                 {"is not a valid URDF", "kinematic loop", "link 'base' is its own ancestor",
                  "'joint1'", "'joint2'", "'joint3'"});
}

TEST_CASE("branching with a movable joint off the chain") {
  check_contains(load_error("branching.urdf"),
                 {"link 'link1' has movable child joint 'finger_joint' that is not on the chain "
                  "from 'base' to 'link2' (branching is not supported"});
}

TEST_CASE("branching with a movable joint below a fixed off-chain link") {
  check_contains(load_error("branching_via_fixed.urdf"),
                 {"link 'camera_mount' has movable child joint 'camera_tilt'",
                  "rigidly attached to chain link 'link1'"});
}

TEST_CASE("floating joint on the chain") {
  check_contains(load_error("floating.urdf"), {"joint 'joint2' has unsupported type 'floating'"});
}

TEST_CASE("planar joint on the chain") {
  check_contains(load_error("planar.urdf"), {"joint 'joint2' has unsupported type 'planar'"});
}

TEST_CASE("unknown joint type") {
  check_contains(load_error("unknown_type.urdf"), {"is not a valid URDF", "joint2", "ball"});
}

TEST_CASE("inertial without mass") {
  // urdfdom logs an error but still returns a model; the log decides.
  check_contains(load_error("missing_mass.urdf"),
                 {"is not a valid URDF", "must have a mass element", "Link [link2]"});
}

TEST_CASE("zero mass") {
  check_contains(load_error("zero_mass.urdf"), {"link 'link2' has non-positive mass 0"});
}

TEST_CASE("negative mass") {
  check_contains(load_error("negative_mass.urdf"), {"link 'link2' has non-positive mass -2.5"});
}

TEST_CASE("moving link without any inertial") {
  check_contains(load_error("moving_link_no_inertial.urdf"),
                 {"link 'link2' has no inertial (mass) but is moved by joint 'joint2'"});
}

TEST_CASE("inertia that is not positive definite") {
  check_contains(load_error("non_pd_inertia.urdf"),
                 {"link 'link2' inertia is not positive definite: principal moments -0.01, 0.01, "
                  "0.03"});
}

TEST_CASE("point mass (all-zero inertia) is not positive definite") {
  check_contains(load_error("point_mass_inertia.urdf"),
                 {"link 'link2' inertia is not positive definite: principal moments 0, 0, 0"});
}

TEST_CASE("inertia violating the triangle inequality") {
  check_contains(load_error("triangle_violation.urdf"),
                 {"link 'link2' inertia violates the triangle inequality: principal moments 0.1, "
                  "0.1, 0.3"});
}

TEST_CASE("zero joint axis") {
  check_contains(load_error("zero_axis.urdf"), {"joint 'joint2' has a zero axis"});
}

TEST_CASE("non-unit joint axis") {
  // urdfdom stores the axis as written; 0.6^2 + 0.81^2 = 1.0161.
  check_contains(load_error("non_unit_axis.urdf"),
                 {"joint 'joint2' axis (0, 0.6, 0.81) is not a unit vector (norm 1.00801"});
}

TEST_CASE("revolute joint without limit") {
  check_contains(load_error("revolute_no_limit.urdf"),
                 {"is not a valid URDF", "Joint [joint2]", "REVOLUTE", "does not specify limits"});
}

TEST_CASE("continuous joint without limit") {
  // urdfdom accepts this; velocity and effort limits are still needed.
  check_contains(load_error("continuous_no_limit.urdf"),
                 {"joint 'joint2' (continuous) has no <limit>"});
}

TEST_CASE("lower limit not below upper limit") {
  check_contains(load_error("lower_not_below_upper.urdf"),
                 {"joint 'joint2'", "lower limit 1.5", "upper limit -1.5"});
}

TEST_CASE("zero velocity limit") {
  check_contains(load_error("zero_velocity.urdf"),
                 {"joint 'joint2' has non-positive velocity limit 0"});
}

TEST_CASE("zero effort limit") {
  check_contains(load_error("zero_effort.urdf"),
                 {"joint 'joint2' has non-positive effort limit 0"});
}

TEST_CASE("mimic joint on the chain") {
  check_contains(load_error("mimic.urdf"), {"joint 'joint2' mimics joint 'joint1'"});
}

TEST_CASE("NaN in a joint origin") {
  // Rejected by urdfdom's number parser; its message names the joint.
  check_contains(load_error("nan_origin.urdf"),
                 {"is not a valid URDF", "[nan]", "origin element for joint [joint2]"});
}

TEST_CASE("Inf in an inertia") {
  // urdfdom logs the error and keeps going with a zeroed inertial; the log decides.
  check_contains(load_error("inf_inertia.urdf"),
                 {"is not a valid URDF", "ixx is not a valid double", "Link [link2]"});
}

TEST_CASE("13 degrees of freedom") {
  check_contains(load_error("too_many_dof.urdf", "base", "link13"),
                 {"chain from 'base' to 'link13' has 13 degrees of freedom; at most 12 are "
                  "supported"});
}

TEST_CASE("no movable joint") {
  check_contains(load_error("zero_dof.urdf"),
                 {"chain from 'base' to 'link2' has no movable joint"});
}

TEST_CASE("unknown base link") {
  check_contains(load_error("unknown_base.urdf", "pedestal", "link2"),
                 {"base link 'pedestal' not found in '" + bad_fixture("unknown_base.urdf") + "'"});
}

TEST_CASE("unknown tip link") {
  check_contains(load_error("unknown_tip.urdf", "base", "gripper"),
                 {"tip link 'gripper' not found in '" + bad_fixture("unknown_tip.urdf") + "'"});
}

TEST_CASE("invalid chain options") {
  const std::string path = bad_fixture("unknown_tip.urdf");  // a valid arm
  check_contains(load_error(path, chain_options("", "link2")), {"base_link is empty"});
  check_contains(load_error(path, chain_options("base", "")), {"tip_link is empty"});
  ChainOptions nan_xyz = chain_options("base", "link2");
  nan_xyz.tool_xyz.y() = kNaN;
  check_contains(load_error(path, nan_xyz), {"tool_xyz", "non-finite"});
  ChainOptions inf_rpy = chain_options("base", "link2");
  inf_rpy.tool_rpy.z() = kInf;
  check_contains(load_error(path, inf_rpy), {"tool_rpy", "non-finite"});
}

TEST_CASE("non-finite numbers that get past urdfdom are rejected") {
  // urdfdom never produces these from text; patch a parsed model instead.
  const std::string xml = file_bytes(bad_fixture("unknown_tip.urdf"));
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(xml);
  REQUIRE(model);
  const ChainOptions options = chain_options("base", "link2");
  REQUIRE(hitflux::codegen::extract_chain(*model, options, "patched").joints.size() == 2);
  urdf::Joint& joint2 = *model->joints_.at("joint2");
  urdf::Inertial& link2 = *model->links_.at("link2")->inertial;
  const auto error_of = [&] {
    try {
      hitflux::codegen::extract_chain(*model, options, "patched");
    } catch (const ModelError& error) {
      return std::string(error.what());
    }
    return std::string("no error");
  };

  SUBCASE("joint origin") {
    joint2.parent_to_joint_origin_transform.position.y = kNaN;
    CHECK(error_of() == "joint 'joint2' origin has a non-finite value");
  }
  SUBCASE("joint axis") {
    joint2.axis.z = kInf;
    CHECK(error_of() == "joint 'joint2' axis has a non-finite value");
  }
  SUBCASE("joint limit") {
    joint2.limits->upper = kInf;
    CHECK(error_of() == "joint 'joint2' limit has a non-finite value");
  }
  SUBCASE("mass") {
    link2.mass = kNaN;
    CHECK(error_of() == "link 'link2' inertial has a non-finite value");
  }
  SUBCASE("inertia") {
    link2.iyz = -kInf;
    CHECK(error_of() == "link 'link2' inertial has a non-finite value");
  }
  SUBCASE("inertial origin") {
    link2.origin.position.x = kNaN;
    CHECK(error_of() == "link 'link2' inertial has a non-finite value");
  }
}

TEST_CASE("urdfdom's console output is captured and console_bridge is restored afterwards") {
  struct Recorder : console_bridge::OutputHandler {
    void log(const std::string& text, console_bridge::LogLevel, const char*, int) override {
      lines.push_back(text);
    }
    std::vector<std::string> lines;
  };
  console_bridge::OutputHandler* const original_handler = console_bridge::getOutputHandler();
  const console_bridge::LogLevel original_level = console_bridge::getLogLevel();
  Recorder outer;
  Recorder inner;
  console_bridge::useOutputHandler(&outer);
  console_bridge::useOutputHandler(&inner);  // outer is now the "previous" handler
  console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_NONE);

  CHECK_THROWS_AS(load_chain(bad_fixture("missing_mass.urdf"), chain_options("base", "link2")),
                  ModelError);

  CHECK(inner.lines.empty());
  CHECK(outer.lines.empty());
  CHECK(console_bridge::getOutputHandler() == &inner);
  CHECK(console_bridge::getLogLevel() == console_bridge::CONSOLE_BRIDGE_LOG_NONE);
  console_bridge::restorePreviousOutputHandler();
  CHECK(console_bridge::getOutputHandler() == &outer);

  // Leave neither recorder installed, not even as the "previous" handler.
  console_bridge::useOutputHandler(original_handler);
  console_bridge::useOutputHandler(original_handler);
  console_bridge::setLogLevel(original_level);
}

// ---------------------------------------------------------------- lumping

TEST_CASE("fixed joints are merged and inertials lumped as computed by hand") {
  const std::string path = HITFLUX_TEST_DATA_DIR "/urdf/good_lumping.urdf";
  ChainOptions options = chain_options("base", "tool_link");
  options.tool_xyz = Eigen::Vector3d(0.01, 0.0, 0.0);
  options.tool_rpy = Eigen::Vector3d(0.0, 0.0, kPi / 2);
  const ChainDescription chain = load_chain(path, options);

  CHECK(chain.robot_name == "good_lumping");
  CHECK(chain.base_link == "base");
  CHECK(chain.tip_link == "tool_link");
  CHECK(chain.urdf_sha256 == hitflux::codegen::sha256_hex(file_bytes(path)));
  REQUIRE(chain.joints.size() == 2);

  // Rotations by hand: Rz(90) maps x->y, y->-x; Rx(90) maps y->z, z->-y.
  Eigen::Matrix3d rz90;
  rz90 << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  Eigen::Matrix3d rz90_rx90;  // Rz(90) * Rx(90)
  rz90_rx90 << 0, 0, 1, 1, 0, 0, 0, 1, 0;

  const ChainJoint& j1 = chain.joints[0];
  CHECK(j1.name == "j1");
  CHECK(j1.child_link == "l1");
  CHECK(j1.kind == JointKind::kRevolute);
  // base -> base_plate (0, 0, 0.05), then j1 (0, 0, 0.1) with yaw 90 deg.
  check_near(j1.origin_rotation, rz90);
  check_near(j1.origin_translation, Eigen::Vector3d(0, 0, 0.15));
  check_near(j1.axis, Eigen::Vector3d(0, 0, 1), 0.0);
  CHECK(j1.lower == -1.0);
  CHECK(j1.upper == 1.0);
  CHECK(j1.velocity == 2.0);
  CHECK(j1.effort == 10.0);

  const ChainJoint& j2 = chain.joints[1];
  CHECK(j2.name == "j2");
  CHECK(j2.child_link == "l2");
  // f1: (0.3, 0, 0.2) yaw 90; j2: (0.1, 0, 0) roll 90, i.e. (0, 0.1, 0) in l1.
  check_near(j2.origin_rotation, rz90_rx90);
  check_near(j2.origin_translation, Eigen::Vector3d(0.3, 0.1, 0.2));
  check_near(j2.axis, Eigen::Vector3d(0, 1, 0), 0.0);
  CHECK(j2.lower == -2.0);
  CHECK(j2.upper == 2.0);

  // l1 lumped = l1 (2 kg at (0, 0, 0.2); roll 90 deg turns
  // [[0.01, 0.002, 0], [0.002, 0.02, 0], [0, 0, 0.025]] into
  // [[0.01, 0, 0.002], [0, 0.025, 0], [0.002, 0, 0.02]])
  // + l1_mid (1 kg at f1 * (0.1, 0, 0) = (0.3, 0.1, 0.2); yaw 90 deg turns
  // diag(0.0015, 0.002, 0.003) into diag(0.002, 0.0015, 0.003)).
  // COM = (2 (0, 0, 0.2) + (0.3, 0.1, 0.2)) / 3 = (0.1, 1/30, 0.2); offsets from
  // it d_l1 = (-0.1, -1/30, 0), d_mid = (0.2, 1/15, 0); parallel axis m (|d|^2 E - d d^T).
  const auto& l1 = j1.inertial;
  CHECK(l1.mass == doctest::Approx(3.0).epsilon(1e-15));
  check_near(l1.com, Eigen::Vector3d(0.1, 1.0 / 30.0, 0.2));
  Eigen::Matrix3d l1_inertia;
  const double l1_xx = 0.01 + 0.002 + 2.0 * (1.0 / 900.0) + 1.0 * (1.0 / 225.0);
  const double l1_yy = 0.025 + 0.0015 + 2.0 * 0.01 + 1.0 * 0.04;
  const double l1_zz = 0.02 + 0.003 + 2.0 * (0.01 + 1.0 / 900.0) + 1.0 * (0.04 + 1.0 / 225.0);
  const double l1_xy = -2.0 * (-0.1) * (-1.0 / 30.0) - 1.0 * 0.2 * (1.0 / 15.0);
  const double l1_xz = 0.002;
  l1_inertia << l1_xx, l1_xy, l1_xz, l1_xy, l1_yy, 0.0, l1_xz, 0.0, l1_zz;
  check_near(l1.inertia, l1_inertia);

  // l2 lumped = l2 (0.5 kg at (0, 0, 0.1); pitch 90 deg turns diag(0.004, 0.005, 0.006)
  // into diag(0.006, 0.005, 0.004)) + payload below the tip (0.5 kg at
  // f2 * f3 = (0.05, 0, 0.2), diag(1e-4, 1e-4, 1e-4)). COM (0.025, 0, 0.15);
  // d = -+(0.025, 0, 0.05), each 0.5 kg.
  const auto& l2 = j2.inertial;
  CHECK(l2.mass == doctest::Approx(1.0).epsilon(1e-15));
  check_near(l2.com, Eigen::Vector3d(0.025, 0.0, 0.15));
  Eigen::Matrix3d l2_inertia;
  const double l2_xx = 0.006 + 0.0001 + 2 * 0.5 * (0.05 * 0.05);
  const double l2_yy = 0.005 + 0.0001 + 2 * 0.5 * (0.025 * 0.025 + 0.05 * 0.05);
  const double l2_zz = 0.004 + 0.0001 + 2 * 0.5 * (0.025 * 0.025);
  const double l2_xz = -2 * 0.5 * (0.025 * 0.05);
  l2_inertia << l2_xx, 0.0, l2_xz, 0.0, l2_yy, 0.0, l2_xz, 0.0, l2_zz;
  check_near(l2.inertia, l2_inertia);

  // Tool: f2 (0, 0, 0.2), then the offset (0.01, 0, 0) with yaw 90 deg.
  check_near(chain.tool_rotation, rz90);
  check_near(chain.tool_translation, Eigen::Vector3d(0.01, 0.0, 0.2));
}

TEST_CASE("URDF rpy convention is R = Rz(yaw) Ry(pitch) Rx(roll)") {
  using hitflux::codegen::rotation_from_rpy;
  // Yaw 90 deg maps x to y; roll 90 deg maps y to z.
  check_near(rotation_from_rpy(Eigen::Vector3d(0, 0, kPi / 2)) * Eigen::Vector3d::UnitX(),
             Eigen::Vector3d::UnitY());
  check_near(rotation_from_rpy(Eigen::Vector3d(kPi / 2, 0, 0)) * Eigen::Vector3d::UnitY(),
             Eigen::Vector3d::UnitZ());
  // Agrees with urdfdom's own rpy -> quaternion conversion.
  urdf::Rotation urdf_rotation;
  urdf_rotation.setFromRPY(0.3, -0.7, 1.1);
  const Eigen::Quaterniond q(urdf_rotation.w, urdf_rotation.x, urdf_rotation.y, urdf_rotation.z);
  check_near(rotation_from_rpy(Eigen::Vector3d(0.3, -0.7, 1.1)), q.toRotationMatrix());
  check_near(rotation_from_rpy(Eigen::Vector3d(0.3, -0.7, 1.1)),
             rot_z(1.1) * rot_y(-0.7) * rot_x(0.3));
}

// ---------------------------------------------------------------- robots

TEST_CASE("iiwa7 loads with its limits, the hitting block and the tool point") {
  const CodegenConfig config = hitflux::codegen::read_codegen_config(robot_file("iiwa7.codegen"));
  CHECK(config.name == "iiwa7");
  CHECK(config.cpp_namespace == "hitflux::robots::iiwa7");
  CHECK(config.chain.base_link == "iiwa7_link_0");
  CHECK(config.chain.tip_link == "iiwa7_tool");
  const ChainDescription chain = load_chain(robot_file("iiwa7.urdf"), config.chain);

  REQUIRE(chain.joints.size() == 7);
  const double limit_deg[] = {170, 120, 170, 120, 170, 120, 175};
  const double velocity_deg[] = {98, 98, 100, 130, 140, 180, 180};
  const double effort[] = {176, 176, 110, 110, 110, 40, 40};
  const Eigen::Vector3d axes[] = {{0, 0, 1}, {0, 1, 0}, {0, 0, 1}, {0, -1, 0},
                                  {0, 0, 1}, {0, 1, 0}, {0, 0, 1}};
  for (std::size_t i = 0; i < 7; ++i) {
    const ChainJoint& joint = chain.joints[i];
    CAPTURE(i);
    CHECK(joint.name == "iiwa7_A" + std::to_string(i + 1));
    CHECK(joint.child_link == "iiwa7_link_" + std::to_string(i + 1));
    CHECK(joint.kind == JointKind::kRevolute);
    CHECK(joint.lower == doctest::Approx(-deg(limit_deg[i])).epsilon(1e-15));
    CHECK(joint.upper == doctest::Approx(deg(limit_deg[i])).epsilon(1e-15));
    CHECK(joint.velocity == doctest::Approx(deg(velocity_deg[i])).epsilon(1e-15));
    CHECK(joint.effort == effort[i]);
    check_near(joint.axis, axes[i], 0.0);
    check_near(joint.origin_rotation, Eigen::Matrix3d::Identity(), 0.0);
  }
  CHECK(chain.joints[0].velocity == 1.7104226669544429);

  const double link_masses =
      3.394011 + 4.031991 + 3.394011 + 4.031989 + 1.529239 + 2.403626 + 0.259474;
  const double block_mass = 0.3;
  CHECK(total_lumped_mass(chain) == doctest::Approx(link_masses + block_mass).epsilon(1e-14));

  // Link 7 + block: block COM 0.035 + 0.025 m along link-7 z.
  const auto& link7 = chain.joints[6].inertial;
  CHECK(link7.mass == doctest::Approx(0.259474 + 0.3).epsilon(1e-14));
  check_near(link7.com,
             Eigen::Vector3d(0.259474 * 3e-6, 0.259474 * -2e-6, 0.259474 * 0.013782 + 0.3 * 0.06) /
                 (0.259474 + 0.3));

  // Tool point at the block centre, 0.06 m along link-7 z.
  check_near(chain.tool_translation, Eigen::Vector3d(0, 0, 0.06));
  check_near(chain.tool_rotation, Eigen::Matrix3d::Identity(), 0.0);

  // Sum of the joint offsets along z at q = 0 = the 1.266 m flange height + 0.025.
  double height = 0.0;
  for (const ChainJoint& joint : chain.joints) height += joint.origin_translation.z();
  CHECK(height + chain.tool_translation.z() == doctest::Approx(1.291).epsilon(1e-14));
}

TEST_CASE("iiwa14_pybullet loads with the paper's simulation figures") {
  const CodegenConfig config =
      hitflux::codegen::read_codegen_config(robot_file("iiwa14_pybullet.codegen"));
  CHECK(config.name == "iiwa14_pybullet");
  CHECK(config.chain.tip_link == "iiwa14_link_7");
  check_near(config.chain.tool_xyz, Eigen::Vector3d(0, 0, 0.02), 0.0);
  const ChainDescription chain = load_chain(robot_file("iiwa14_pybullet.urdf"), config.chain);

  REQUIRE(chain.joints.size() == 7);
  const double limit[] = {2.96705972839, 2.09439510239, 2.96705972839, 2.09439510239,
                          2.96705972839, 2.09439510239, 3.05432619099};
  const double velocity[] = {1.48, 1.48, 1.74, 1.30, 2.26, 2.35, 2.35};
  const double effort[] = {320, 320, 176, 176, 110, 40, 40};
  for (std::size_t i = 0; i < 7; ++i) {
    const ChainJoint& joint = chain.joints[i];
    CAPTURE(i);
    CHECK(joint.name == "iiwa14_joint_" + std::to_string(i + 1));
    CHECK(joint.child_link == "iiwa14_link_" + std::to_string(i + 1));
    CHECK(joint.lower == -limit[i]);
    CHECK(joint.upper == limit[i]);
    CHECK(joint.velocity == velocity[i]);
    CHECK(joint.effort == effort[i]);
    check_near(joint.axis, Eigen::Vector3d(0, 0, 1), 0.0);
  }
  // Joint 2: rpy (1.57079632679, 0, 3.14159265359) as in the file, within 5e-12 of
  // (pi/2, 0, pi) and snapped to that rotation exactly.
  check_near(chain.joints[1].origin_rotation,
             rot_z(3.14159265359) * rot_y(0.0) * rot_x(1.57079632679), 1e-11);
  Eigen::Matrix3d half_turn_then_quarter;
  half_turn_then_quarter << -1, 0, 0, 0, 0, 1, 0, 1, 0;
  CHECK(chain.joints[1].origin_rotation == half_turn_then_quarter);

  CHECK(total_lumped_mass(chain) ==
        doctest::Approx(4 + 4 + 3 + 2.7 + 1.7 + 1.8 + 0.3).epsilon(1e-14));
  check_near(chain.joints[6].inertial.com, Eigen::Vector3d(0, 0, 0.02));
  check_near(chain.tool_translation, Eigen::Vector3d(0, 0, 0.02), 0.0);
}

TEST_CASE("testarm6 loads: prismatic, continuous, fixed links, branch and tool offset") {
  const CodegenConfig config =
      hitflux::codegen::read_codegen_config(robot_file("testarm6.codegen"));
  CHECK(config.name == "testarm6");
  const ChainDescription chain = load_chain(robot_file("testarm6.urdf"), config.chain);

  REQUIRE(chain.joints.size() == 6);
  const JointKind kinds[] = {JointKind::kRevolute, JointKind::kRevolute, JointKind::kPrismatic,
                             JointKind::kRevolute, JointKind::kRevolute, JointKind::kContinuous};
  for (std::size_t i = 0; i < 6; ++i) {
    CAPTURE(i);
    CHECK(chain.joints[i].name == "ta6_joint_" + std::to_string(i + 1));
    CHECK(chain.joints[i].child_link == "ta6_link_" + std::to_string(i + 1));
    CHECK(chain.joints[i].kind == kinds[i]);
  }
  const ChainJoint& slide = chain.joints[2];
  CHECK(slide.lower == 0.0);
  CHECK(slide.upper == 0.3);
  CHECK(slide.velocity == 0.5);
  CHECK(slide.effort == 600.0);
  // elbow_mount (0.4, 0, 0) yaw 0.5, slide_mount (0.06, 0, 0) roll 90 deg, joint 3 (0.05, 0, 0).
  check_near(slide.origin_rotation, rot_z(0.5) * rot_x(kPi / 2));
  check_near(slide.origin_translation,
             Eigen::Vector3d(0.4 + 0.11 * std::cos(0.5), 0.11 * std::sin(0.5), 0.0));

  check_near(chain.joints[3].axis, Eigen::Vector3d(0, 0.6, 0.8), 1e-15);
  const ChainJoint& wrist = chain.joints[5];
  CHECK(wrist.lower == -kInf);
  CHECK(wrist.upper == kInf);
  CHECK(wrist.velocity == 4.0);
  CHECK(wrist.effort == 15.0);

  // Link 2 carries the elbow housing, link 3 the sensor box.
  CHECK(chain.joints[1].inertial.mass == doctest::Approx(4.1 + 0.9).epsilon(1e-14));
  CHECK(chain.joints[2].inertial.mass == doctest::Approx(2.0 + 0.35).epsilon(1e-14));
  CHECK(total_lumped_mass(chain) ==
        doctest::Approx(3.2 + 4.1 + 0.9 + 2.0 + 0.35 + 1.4 + 1.0 + 0.4).epsilon(1e-14));

  // Tool: flange (0, 0, 0.03) yaw 45 deg, then (0, 0.02, 0.11) with rpy (0, -0.3, 0.5).
  const double s45 = std::sqrt(0.5);
  check_near(chain.tool_translation, Eigen::Vector3d(-0.02 * s45, 0.02 * s45, 0.14));
  check_near(chain.tool_rotation, rot_z(kPi / 4) * rot_z(0.5) * rot_y(-0.3));
}

// ---------------------------------------------------------------- rotation snap

namespace {

/// Every occurrence of `from` in `text` replaced by `to`; `count` says how many.
std::string replaced(std::string text, const std::string& from, const std::string& to, int& count) {
  count = 0;
  for (std::size_t at = text.find(from); at != std::string::npos;
       at = text.find(from, at + to.size())) {
    text.replace(at, from.size(), to);
    ++count;
  }
  return text;
}

/// The chain of `robot`'s config from the URDF text `urdf`.
ChainDescription robot_chain_from_text(const std::string& robot, const std::string& urdf) {
  const CodegenConfig config =
      hitflux::codegen::read_codegen_config(robot_file(robot + ".codegen"));
  return hitflux::codegen::load_chain_from_text(urdf, robot + ".urdf", config.chain);
}

/// kGeneratedOperations of the model emitted for `chain`.
std::size_t generated_operations(const ChainDescription& chain, const std::string& robot) {
  hitflux::codegen::EmitOptions options;
  options.name = robot;
  options.cpp_namespace = "hitflux::robots::" + robot;
  options.urdf_file_name = robot + ".urdf";
  const std::string header = hitflux::codegen::emit_robot(chain, options).header;
  const std::string key = "kGeneratedOperations = ";
  const std::size_t at = header.find(key);
  REQUIRE(at != std::string::npos);
  return std::stoul(header.substr(at + key.size()));
}

bool mentions(const std::vector<std::string>& lines, const std::string& part) {
  return std::any_of(lines.begin(), lines.end(),
                     [&](const std::string& l) { return l.find(part) != std::string::npos; });
}

}  // namespace

TEST_CASE("rpy angles with 9 digits of pi/2 give the same model as exact ones") {
  // testarm6 writes pi/2 to 17 digits; Universal Robots' descriptions write 1.570796327,
  // 3.2e-10 off, which leaves rotation entries of 3.2e-10 where the exact model has zeros.
  int replacements = 0;
  const std::string exact = file_bytes(robot_file("testarm6.urdf"));
  const std::string nine_digits =
      replaced(exact, "1.5707963267948966", "1.570796327", replacements);
  REQUIRE(replacements == 5);
  const ChainDescription from_exact = robot_chain_from_text("testarm6", exact);
  const ChainDescription from_nine = robot_chain_from_text("testarm6", nine_digits);
  CHECK(generated_operations(from_nine, "testarm6") ==
        generated_operations(from_exact, "testarm6"));
  for (std::size_t i = 0; i < from_exact.joints.size(); ++i) {
    INFO(from_exact.joints[i].name);
    CHECK(from_nine.joints[i].origin_rotation == from_exact.joints[i].origin_rotation);
  }
  CHECK(from_nine.tool_rotation == from_exact.tool_rotation);
  CHECK(mentions(from_nine.snapped, "joint 'ta6_joint_2' origin rotation (1, 1): "));
}

TEST_CASE("iiwa14 with 9-digit pi/2 and pi gives the operations of its 12-digit URDF") {
  int half_pi = 0, pi = 0;
  const std::string twelve = file_bytes(robot_file("iiwa14_pybullet.urdf"));
  const std::string nine = replaced(replaced(twelve, "1.57079632679", "1.570796327", half_pi),
                                    "3.14159265359", "3.141592654", pi);
  REQUIRE(half_pi == 6);
  REQUIRE(pi == 4);
  const ChainDescription from_twelve = robot_chain_from_text("iiwa14_pybullet", twelve);
  const ChainDescription from_nine = robot_chain_from_text("iiwa14_pybullet", nine);
  CHECK(generated_operations(from_nine, "iiwa14_pybullet") ==
        generated_operations(from_twelve, "iiwa14_pybullet"));
  CHECK(mentions(from_nine.snapped, "joint 'iiwa14_joint_2' origin rotation"));
}

TEST_CASE("rotations farther than 1e-8 from a multiple of pi/2 are not snapped") {
  const auto urdf = [](const std::string& rpy) {
    return "<robot name=\"r\"><link name=\"base\"/><link name=\"tip\"><inertial><mass value=\"1\"/>"
           "<inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" "
           "izz=\"1\"/></inertial></link>"
           "<joint name=\"j\" type=\"revolute\"><parent link=\"base\"/><child link=\"tip\"/>"
           "<origin xyz=\"0 0 0.1\" rpy=\"" +
           rpy +
           "\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" velocity=\"1\" "
           "effort=\"1\"/></joint></robot>";
  };
  const ChainDescription small = hitflux::codegen::load_chain_from_text(
      urdf("2e-8 0 0"), "x.urdf", chain_options("base", "tip"));
  CHECK(small.snapped.empty());
  CHECK(small.joints[0].origin_rotation(2, 1) == doctest::Approx(2e-8).epsilon(1e-6));
  const ChainDescription tiny = hitflux::codegen::load_chain_from_text(
      urdf("5e-9 0 0"), "x.urdf", chain_options("base", "tip"));
  CHECK(tiny.joints[0].origin_rotation == Eigen::Matrix3d::Identity());
  REQUIRE(tiny.snapped.size() == 2);
  CHECK(tiny.snapped[0].rfind("joint 'j' origin rotation (1, 2): -", 0) == 0);
  CHECK(tiny.snapped[1].rfind("joint 'j' origin rotation (2, 1): ", 0) == 0);
  for (const std::string& line : tiny.snapped) {
    INFO(line);
    CHECK(line.find("e-09 -> 0") != std::string::npos);
  }
}

TEST_CASE("a '%' anywhere in the URDF is refused with its line, before urdfdom sees it") {
  const std::string urdf =
      "<robot name=\"r\">\n<link name=\"base\"/>\n<link name=\"tip%s\"/>\n</robot>\n";
  CHECK_THROWS_WITH_AS(
      hitflux::codegen::load_chain_from_text(urdf, "p.urdf", chain_options("base", "tip")),
      doctest::Contains("'p.urdf' has a '%' at offset 52 (line 3)"), hitflux::codegen::ModelError);
}

TEST_CASE("a small angle among generic ones is kept: snapping it alone would break the rotation") {
  // rpy (0.3, 5e-9, 0.7): R(2, 0) = -sin(5e-9) is within 1e-8 of 0, but the same small
  // angle also sits inside the O(1) entries; zeroing R(2, 0) alone would leave columns
  // 0 and 1 1.5e-9 from orthogonal.
  const std::string urdf =
      "<robot name=\"r\"><link name=\"base\"/><link name=\"tip\"><inertial><mass value=\"1\"/>"
      "<inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial></link>"
      "<joint name=\"j\" type=\"revolute\"><parent link=\"base\"/><child link=\"tip\"/>"
      "<origin xyz=\"0 0 0.1\" rpy=\"0.3 5e-9 0.7\"/><axis xyz=\"0 0 1\"/>"
      "<limit lower=\"-1\" upper=\"1\" velocity=\"1\" effort=\"1\"/></joint></robot>";
  const ChainDescription chain =
      hitflux::codegen::load_chain_from_text(urdf, "x.urdf", chain_options("base", "tip"));
  const Eigen::Matrix3d& R = chain.joints[0].origin_rotation;
  CHECK((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-15);
  // Independent of the front end: URDF's rpy is R = Rz(yaw) Ry(pitch) Rx(roll).
  const Eigen::Matrix3d expected = (Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()) *
                                    Eigen::AngleAxisd(5e-9, Eigen::Vector3d::UnitY()) *
                                    Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()))
                                       .toRotationMatrix();
  CHECK((R - expected).cwiseAbs().maxCoeff() < 1e-15);
  CHECK(R(2, 0) == doctest::Approx(-5e-9).epsilon(1e-6));
  CHECK_FALSE(mentions(chain.snapped, "joint 'j' origin rotation"));
}
