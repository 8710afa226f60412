// Scenario files: the shipped ones load, and bad ones are rejected with a
// message naming the field.
#include <doctest/doctest.h>

#include <stdexcept>
#include <string>

#include "hitflux/sim/scenario.hpp"
#include "hitflux/robots/iiwa7.hpp"
#include "hitflux/robots/testarm6.hpp"

using hitflux::sim::parse_scenario;

namespace {

const std::string kValid = R"(
robot = "iiwa7"
seed = 3
[simulation]
control_rate = 500.0
physics_substeps = 2
[actuation]
mode = "velocity"
[striker]
shape = "sphere"
radius = 0.025
[table]
size = [1.6, 1.2, 0.05]
position = [1.25, 0.0, 0.175]
[[box]]
size = [0.1, 0.1, 0.1]
position = [0.75, 0.0, 0.25]
mass = 0.4
friction = 0.3
restitution = 0.5
[controller]
mode = "specific_inertia"
desired_flux = 0.5
initial_q = [-0.6, 0.5, 0.0, -1.9, 0.0, 0.6, 0.0]
q_m_seed = [0.0, 1.0, 0.0, -1.4, 0.0, -0.8, 0.0]
)";

/// kValid with the first occurrence of `from` replaced by `to`.
std::string edited(const std::string& from, const std::string& to) {
  std::string text = kValid;
  const auto at = text.find(from);
  REQUIRE(at != std::string::npos);
  return text.replace(at, from.size(), to);
}

void expect_rejected(const std::string& text, const std::string& field, const std::string& detail) {
  CAPTURE(field);
  CHECK_THROWS_WITH_AS(parse_scenario(text, "bad.toml"), doctest::Contains(field.c_str()),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(parse_scenario(text, "bad.toml"), doctest::Contains(detail.c_str()),
                       std::invalid_argument);
}

}  // namespace

TEST_CASE("a valid scenario is read field by field; the shipped default loads") {
  const hitflux::sim::Scenario s = parse_scenario(kValid, "valid.toml");
  CHECK(s.seed == 3);
  CHECK(s.control_rate == 500.0);
  CHECK(s.physics_substeps == 2);
  CHECK(s.physics_step() == doctest::Approx(1e-3));
  CHECK(s.actuation == hitflux::sim::Actuation::kVelocityMotors);
  CHECK(s.striker.shape == hitflux::sim::StrikerSpec::Shape::kSphere);
  CHECK(s.striker.radius == 0.025);
  REQUIRE(s.boxes.size() == 1);
  CHECK(s.boxes[0].position.x() == 0.75);
  CHECK(s.controller.mode == hitflux::ControlMode::kSpecificInertia);
  CHECK(s.controller.desired_flux == 0.5);
  CHECK(s.controller.object_mass == 0.4);  // absent: the box's true mass
  CHECK(s.controller.initial_q.size() == 7);

  const hitflux::sim::Scenario d =
      hitflux::sim::load_scenario(std::string(HITFLUX_SIM_SCENARIO_DIR) + "/hit_default.toml");
  CHECK(d.robot == "iiwa7");
  CHECK(d.actuation == hitflux::sim::Actuation::kTorque);
  CHECK(d.controller.desired_flux == 0.6);
  CHECK(d.controller.direction.isApprox(Eigen::Vector3d::UnitX()));
  CHECK(d.target_box().mass == 0.4);
}

TEST_CASE("bad scenario files are rejected naming the field") {
  SUBCASE("unknown keys") {
    expect_rejected(edited("friction = 0.3", "friction = 0.3\ncolour = \"red\""), "box[0].colour",
                    "unknown key");
    expect_rejected(edited("seed = 3", "seed = 3\ngravity = 9.81"), "'gravity'", "unknown key");
    expect_rejected(edited("physics_substeps = 2", "physics_substeps = 2\nsubstep = 2"),
                    "simulation.substep", "unknown key");
  }
  SUBCASE("negative or zero mass") {
    expect_rejected(edited("mass = 0.4", "mass = -0.4"), "box[0].mass", "-0.4");
    expect_rejected(edited("mass = 0.4", "mass = 0"), "box[0].mass", "> 0 kg");
  }
  SUBCASE("box inside the table") {
    expect_rejected(edited("position = [0.75, 0.0, 0.25]", "position = [0.75, 0.0, 0.22]"),
                    "box[0].position", "inside the table");
  }
  SUBCASE("target out of reach") {
    expect_rejected(edited("position = [0.75, 0.0, 0.25]", "position = [1.9, 0.0, 0.25]"),
                    "box[0].position", "out of reach");
  }
  SUBCASE("values out of range or of the wrong type") {
    expect_rejected(edited("restitution = 0.5", "restitution = 1.5"), "box[0].restitution",
                    "[0, 1]");
    expect_rejected(edited("mass = 0.4", "mass = \"heavy\""), "box[0].mass",
                    "must be a finite number, got 'heavy'");
    expect_rejected(edited("friction = 0.3", "friction = -0.1"), "box[0].friction", ">= 0");
    expect_rejected(edited("size = [0.1, 0.1, 0.1]", "size = [0.1, 0.1]"), "box[0].size",
                    "3 components");
    expect_rejected(edited("mode = \"velocity\"", "mode = \"force\""), "actuation.mode", "'force'");
    expect_rejected(edited("mode = \"specific_inertia\"", "mode = \"fast\""), "controller.mode",
                    "'fast'");
    expect_rejected(edited("physics_substeps = 2", "physics_substeps = 0"),
                    "simulation.physics_substeps", "got 0");
    expect_rejected(edited("control_rate = 500.0", "control_rate = -1.0"),
                    "simulation.control_rate", "> 0 Hz");
    expect_rejected(edited("robot = \"iiwa7\"", "robot = \"ur5\""), "robot", "'ur5'");
    expect_rejected(edited("desired_flux = 0.5", "desired_flux = 0.5\ntarget_box = 2"),
                    "controller.target_box", "names no box");
    expect_rejected(edited("shape = \"sphere\"", "shape = \"cone\""), "striker.shape", "'cone'");
    expect_rejected(edited("desired_flux = 0.5", "desired_flux = 0.5\nface_alignment_rate = 0"),
                    "controller.face_alignment_rate", "> 0 1/s");
  }
  SUBCASE("joint vectors checked against the robot") {
    expect_rejected(
        edited("initial_q = [-0.6, 0.5, 0.0, -1.9, 0.0, 0.6, 0.0]", "initial_q = [0.0, 0.5]"),
        "controller.initial_q", "7 entries");
    expect_rejected(edited("initial_q = [-0.6, 0.5, 0.0, -1.9, 0.0, 0.6, 0.0]",
                           "initial_q = [-0.6, 2.5, 0.0, -1.9, 0.0, 0.6, 0.0]"),
                    "controller.initial_q[1]", "iiwa7_A2");
  }
  SUBCASE("the experiments' fields") {
    expect_rejected(edited("mode = \"specific_inertia\"", "mode = \"inertia_qp\""),
                    "controller.desired_inertia_matrix", "required by mode 'inertia_qp'");
    expect_rejected(edited("desired_flux = 0.5",
                           "desired_flux = 0.5\ndesired_inertia_matrix = [[1, 0, 0], [0, -1, 0], "
                           "[0, 0, 1]]"),
                    "controller.desired_inertia_matrix", "positive definite");
    expect_rejected(edited("desired_flux = 0.5",
                           "desired_flux = 0.5\ndesired_inertia_matrix = [[1, 0], [0, 1]]"),
                    "controller.desired_inertia_matrix", "3 rows of 3");
    expect_rejected(edited("desired_flux = 0.5", "desired_flux = 0.5\nmotion = \"wander\""),
                    "controller.motion", "'wander'");
    expect_rejected(edited("desired_flux = 0.5", "desired_flux = 0.5\ntarget = [3.0, 0.0, 0.5]"),
                    "controller.target", "out of reach");
    expect_rejected(edited("restitution = 0.5", "restitution = 0.5\nlaunch_time = -1.0"),
                    "box[0].launch_time", ">= 0 s");
    const hitflux::sim::Scenario qp = parse_scenario(
        edited("mode = \"specific_inertia\"",
               "mode = \"inertia_qp\"\nmotion = \"reach\"\ntarget = [0.5, 0.2, 0.5]\n"
               "desired_inertia_matrix = [[3.0, 0.5, 0.0], [0.5, 2.0, 0.0], [0.0, 0.0, 1.0]]"),
        "qp.toml");
    CHECK(qp.controller.mode == hitflux::ControlMode::kInertiaQp);
    CHECK(qp.controller.motion == hitflux::TaskMotion::kReach);
    REQUIRE(qp.controller.desired_inertia_matrix.has_value());
    CHECK((*qp.controller.desired_inertia_matrix)(0, 1) == 0.5);
    CHECK(qp.hit_point().isApprox(Eigen::Vector3d(0.5, 0.2, 0.5)));
  }
  SUBCASE("syntax errors give the line") {
    expect_rejected(edited("mass = 0.4", "mass = = 0.4"), "bad.toml", "line");
  }
}

TEST_CASE("the DS form, the impact inertia and the QP's task priority: each value read") {
  const hitflux::sim::Scenario defaults = parse_scenario(kValid, "valid.toml");
  CHECK(defaults.controller.ds_form == hitflux::HittingDsForm::kExactSpeed);
  CHECK(defaults.controller.impact_inertia == hitflux::ImpactInertia::kEffectiveMass);
  CHECK(defaults.controller.qp_task_priority);
  const auto with = [](const std::string& line) {
    return parse_scenario(edited("desired_flux = 0.5", "desired_flux = 0.5\n" + line), "v.toml")
        .controller;
  };
  CHECK(with("ds_form = \"paper\"").ds_form == hitflux::HittingDsForm::kPaper);
  CHECK(with("ds_form = \"exact_speed\"").ds_form == hitflux::HittingDsForm::kExactSpeed);
  CHECK(with("ds_form = \"constant_speed\"").ds_form == hitflux::HittingDsForm::kConstantSpeed);
  CHECK(with("impact_inertia = \"directional\"").impact_inertia ==
        hitflux::ImpactInertia::kDirectionalInertia);
  CHECK(with("impact_inertia = \"effective_mass\"").impact_inertia ==
        hitflux::ImpactInertia::kEffectiveMass);
  CHECK(!with("qp_task_priority = false").qp_task_priority);
  CHECK(with("qp_task_priority = true").qp_task_priority);
}

TEST_CASE("a bad DS form, impact inertia or task priority is rejected with the field and value") {
  const auto bad = [](const std::string& line) {
    return edited("desired_flux = 0.5", "desired_flux = 0.5\n" + line);
  };
  expect_rejected(bad("ds_form = \"fast\""), "controller.ds_form",
                  "must be 'exact_speed', 'paper' or 'constant_speed', got 'fast'");
  expect_rejected(bad("ds_form = \"Paper\""), "controller.ds_form", "got 'Paper'");
  expect_rejected(bad("ds_form = 2"), "controller.ds_form", "must be a string, got 2");
  expect_rejected(bad("impact_inertia = \"lambda\""), "controller.impact_inertia",
                  "must be 'effective_mass' or 'directional', got 'lambda'");
  expect_rejected(bad("impact_inertia = 4.6"), "controller.impact_inertia",
                  "must be a string, got 4.6");
  expect_rejected(bad("qp_task_priority = \"yes\""), "controller.qp_task_priority",
                  "must be true or false, got 'yes'");
  expect_rejected(bad("qp_task_priority = 1"), "controller.qp_task_priority",
                  "must be true or false, got 1");
  expect_rejected(bad("qp_task_priority = 0.5"), "controller.qp_task_priority",
                  "must be true or false, got 0.5");
  expect_rejected(bad("qp_priority = false"), "controller.qp_priority", "unknown key");
}

TEST_CASE("a scenario names its robot: the shipped set by name, any generated robot by type") {
  // The shipped set (HITFLUX_ROBOTS) lists its names in the refusal.
  const std::string other = edited("robot = \"iiwa7\"", "robot = \"panda\"");
  CHECK_THROWS_WITH_AS(parse_scenario(other, "other.toml"),
                       doctest::Contains("robot 'panda' is not one of iiwa7, iiwa14_pybullet"),
                       std::invalid_argument);
  // By type: the file must name that robot, and the robot's own checks apply.
  using Iiwa7 = hitflux::robots::iiwa7::Robot;
  using Testarm6 = hitflux::robots::testarm6::Robot;
  const hitflux::sim::Scenario s = hitflux::sim::parse_scenario<Iiwa7>(kValid, "typed.toml");
  CHECK(s.robot == "iiwa7");
  CHECK_THROWS_WITH_AS(hitflux::sim::parse_scenario<Testarm6>(kValid, "typed.toml"),
                       doctest::Contains("robot 'iiwa7' where testarm6 was expected"),
                       std::invalid_argument);
  // A 6-joint robot reading a 7-joint initial_q: the joint count is named.
  const std::string six = edited("robot = \"iiwa7\"", "robot = \"testarm6\"");
  CHECK_THROWS_WITH_AS(hitflux::sim::parse_scenario<Testarm6>(six, "six.toml"),
                       doctest::Contains("controller.initial_q must have 6 entries"),
                       std::invalid_argument);
}

TEST_CASE("a flat striker's face axis: read for a block, refused for a sphere or a non-unit vector") {
  const std::string block = edited("shape = \"sphere\"\nradius = 0.025",
                                   "shape = \"block\"\nsize = [0.06, 0.06, 0.05]");
  CHECK(!parse_scenario(block, "block.toml").striker.face_axis.has_value());
  const auto with_axis = [&](const std::string& axis) {
    std::string text = block;
    const std::string size = "size = [0.06, 0.06, 0.05]";
    return text.replace(text.find(size), size.size(), size + "\nface_axis = " + axis);
  };
  const hitflux::sim::Scenario s = parse_scenario(with_axis("[0.0, 0.0, 1.0]"), "face.toml");
  REQUIRE(s.striker.face_axis.has_value());
  CHECK(*s.striker.face_axis == Eigen::Vector3d::UnitZ());
  expect_rejected(with_axis("[0.0, 0.0, 2.0]"), "striker.face_axis", "unit vector");
  expect_rejected(with_axis("[0.0, 1.0]"), "striker.face_axis", "3");
  expect_rejected(edited("radius = 0.025", "radius = 0.025\nface_axis = [0.0, 0.0, 1.0]"),
                  "striker.face_axis", "a sphere has no face");
}

TEST_CASE("a perturbation: read from its section, each bad value refused with the field") {
  CHECK(!parse_scenario(kValid, "valid.toml").perturbation.any());
  const auto with = [](const std::string& lines) {
    return edited("[striker]", "[perturbation]\n" + lines + "\n[striker]");
  };
  const hitflux::sim::Perturbation p =
      parse_scenario(with("joint_position_noise = 1e-4\njoint_velocity_noise = 0.005\n"
                          "actuation_delay = 2"),
                     "p.toml")
          .perturbation;
  CHECK(p.joint_position_noise == 1e-4);
  CHECK(p.joint_velocity_noise == 0.005);
  CHECK(p.actuation_delay == 2);
  CHECK(p.any());
  expect_rejected(with("joint_position_noise = -1e-4"), "perturbation.joint_position_noise",
                  "must be >= 0 rad, got -0.0001");
  expect_rejected(with("joint_velocity_noise = nan"), "perturbation.joint_velocity_noise",
                  "finite");
  expect_rejected(with("actuation_delay = 101"), "perturbation.actuation_delay",
                  "must be in [0, 100] control periods, got 101");
  expect_rejected(with("actuation_delay = 0.5"), "perturbation.actuation_delay",
                  "must be an integer");
  expect_rejected(with("latency = 1"), "perturbation.latency", "unknown key");
}
