#include "hitflux/sim/scenario.hpp"

#include <toml++/toml.h>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include "hitflux/inertia_metrics.hpp"
#include "hitflux/sim/shipped_robots.hpp"

namespace hitflux::sim {

namespace detail {

void fail(const std::string& source, const std::string& what) {
  throw std::invalid_argument(source + ": " + what);
}

std::string number_text(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

std::string vector_text(const Eigen::Vector3d& v) {
  return "(" + number_text(v.x()) + ", " + number_text(v.y()) + ", " + number_text(v.z()) + ")";
}

}  // namespace detail

namespace {

using detail::fail;
using detail::number_text;
using detail::vector_text;

/// A TOML value as written, for messages.
std::string value_text(const toml::node& node) {
  if (const auto v = node.value_exact<std::string>()) return "'" + *v + "'";
  if (const auto v = node.value_exact<std::int64_t>()) return std::to_string(*v);
  if (const auto v = node.value_exact<double>()) return number_text(*v);
  if (const auto v = node.value_exact<bool>()) return *v ? "true" : "false";
  std::ostringstream type;
  type << node.type();
  return "a value of type " + type.str();
}

/// Reads the keys of one TOML table, remembering which were used, so that
/// finish() can reject the rest by name.
class TableReader {
 public:
  TableReader(const toml::table& table, std::string path, const std::string& source)
      : table_(table), path_(std::move(path)), source_(source) {}

  std::string field(std::string_view key) const {
    return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
  }
  bool has(std::string_view key) const { return table_.contains(key); }

  double number(std::string_view key, double fallback) {
    const toml::node* node = take(key);
    if (node == nullptr) return fallback;
    const auto v = node->value<double>();
    if (!v || !(node->is_floating_point() || node->is_integer()) || !std::isfinite(*v)) {
      fail(source_, field(key) + " must be a finite number, got " + value_text(*node));
    }
    return *v;
  }
  long integer(std::string_view key, long fallback) {
    const toml::node* node = take(key);
    if (node == nullptr) return fallback;
    if (!node->is_integer())
      fail(source_, field(key) + " must be an integer, got " + value_text(*node));
    return static_cast<long>(*node->value<std::int64_t>());
  }
  bool boolean(std::string_view key, bool fallback) {
    const toml::node* node = take(key);
    if (node == nullptr) return fallback;
    if (!node->is_boolean()) {
      fail(source_, field(key) + " must be true or false, got " + value_text(*node));
    }
    return *node->value<bool>();
  }
  std::string text(std::string_view key, const std::string& fallback) {
    const toml::node* node = take(key);
    if (node == nullptr) return fallback;
    if (!node->is_string())
      fail(source_, field(key) + " must be a string, got " + value_text(*node));
    return *node->value<std::string>();
  }
  std::vector<double> numbers(std::string_view key, const std::vector<double>& fallback) {
    const toml::node* node = take(key);
    if (node == nullptr) return fallback;
    const toml::array* array = node->as_array();
    if (array == nullptr) fail(source_, field(key) + " must be an array of numbers");
    std::vector<double> out;
    for (const toml::node& element : *array) {
      const auto v = element.value<double>();
      if (!v || !(element.is_floating_point() || element.is_integer()) || !std::isfinite(*v)) {
        fail(source_, field(key) + " must be an array of finite numbers");
      }
      out.push_back(*v);
    }
    return out;
  }
  Eigen::Vector3d vector3(std::string_view key, const Eigen::Vector3d& fallback) {
    if (!has(key)) return fallback;
    const std::vector<double> v = numbers(key, {});
    if (v.size() != 3) {
      fail(source_, field(key) + " must have 3 components, got " + std::to_string(v.size()));
    }
    return {v[0], v[1], v[2]};
  }
  /// A 3 x 3 matrix as three rows of three numbers.
  std::optional<Eigen::Matrix3d> matrix3(std::string_view key) {
    const toml::node* node = take(key);
    if (node == nullptr) return std::nullopt;
    const toml::array* rows = node->as_array();
    const std::string shape = field(key) + " must be 3 rows of 3 finite numbers ([[a, b, c], ...])";
    if (rows == nullptr || rows->size() != 3) fail(source_, shape);
    Eigen::Matrix3d m;
    for (int i = 0; i < 3; ++i) {
      const toml::array* row = rows->get(static_cast<std::size_t>(i))->as_array();
      if (row == nullptr || row->size() != 3) fail(source_, shape);
      for (int j = 0; j < 3; ++j) {
        const toml::node& e = *row->get(static_cast<std::size_t>(j));
        const auto v = e.value<double>();
        if (!v || !(e.is_floating_point() || e.is_integer()) || !std::isfinite(*v))
          fail(source_, shape);
        m(i, j) = *v;
      }
    }
    return m;
  }
  const toml::table* subtable(std::string_view key) {
    const toml::node* node = take(key);
    if (node == nullptr) return nullptr;
    if (!node->is_table()) fail(source_, field(key) + " must be a table ([" + field(key) + "])");
    return node->as_table();
  }
  const toml::array* array_of_tables(std::string_view key) {
    const toml::node* node = take(key);
    if (node == nullptr) return nullptr;
    if (!node->is_array_of_tables())
      fail(source_, field(key) + " must be an array of tables ([[" + field(key) + "]])");
    return node->as_array();
  }
  /// Rejects every key that was not read.
  void finish() const {
    for (const auto& [key, node] : table_) {
      if (used_.count(std::string(key.str())) == 0) {
        const auto line = node.source().begin.line;
        fail(source_, "unknown key '" + field(key.str()) + "'" +
                          (line > 0 ? " (line " + std::to_string(line) + ")" : ""));
      }
    }
  }

 private:
  const toml::node* take(std::string_view key) {
    used_.insert(std::string(key));
    return table_.get(key);
  }
  const toml::table& table_;
  std::string path_;
  const std::string& source_;
  std::set<std::string> used_;
};

void require_positive(const std::string& source, const std::string& field, double v,
                      const char* unit) {
  if (!(v > 0.0)) fail(source, field + " must be > 0 " + unit + ", got " + number_text(v));
}

void require_positive(const std::string& source, const std::string& field,
                      const Eigen::Vector3d& v) {
  if (!(v.minCoeff() > 0.0))
    fail(source, field + " must be positive in x, y and z (m), got " + vector_text(v));
}

ControlMode parse_mode(const std::string& source, const std::string& field,
                       const std::string& name) {
  if (name == "ik") return ControlMode::kInverseKinematics;
  if (name == "increasing_inertia") return ControlMode::kIncreasingInertia;
  if (name == "specific_inertia") return ControlMode::kSpecificInertia;
  if (name == "high_speed_baseline") return ControlMode::kHighSpeedBaseline;
  if (name == "inertia_qp") return ControlMode::kInertiaQp;
  fail(source, field +
                   " must be one of ik, increasing_inertia, specific_inertia, inertia_qp, "
                   "high_speed_baseline; got '" +
                   name + "'");
}

}  // namespace

const std::vector<std::string>& known_robots() {
  static const std::vector<std::string> names = ShippedRobots::name_list();
  return names;
}

Scenario parse_scenario(std::string_view text, const std::string& source) {
  Scenario s = parse_scenario_fields(text, source);
  check_scenario(s);
  return s;
}

Scenario parse_scenario_fields(std::string_view text, const std::string& source) {
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    fail(source, "TOML syntax error at line " + std::to_string(e.source().begin.line) + ": " +
                     std::string(e.description()));
  }
  Scenario s;
  s.source = source;
  TableReader top(root, "", source);
  s.robot = top.text("robot", s.robot);
  const long seed = top.integer("seed", 0);
  if (seed < 0) fail(source, "seed must be >= 0, got " + std::to_string(seed));
  s.seed = static_cast<unsigned long>(seed);
  s.world.seed = s.seed;
  s.duration = top.number("duration", s.duration);
  require_positive(source, "duration", s.duration, "s");

  if (const toml::table* t = top.subtable("simulation")) {
    TableReader r(*t, "simulation", source);
    s.control_rate = r.number("control_rate", s.control_rate);
    require_positive(source, r.field("control_rate"), s.control_rate, "Hz");
    const long substeps = r.integer("physics_substeps", s.physics_substeps);
    if (substeps < 1 || substeps > 1000) {
      fail(source,
           r.field("physics_substeps") + " must be in [1, 1000], got " + std::to_string(substeps));
    }
    s.physics_substeps = static_cast<int>(substeps);
    s.world.surface_layer = r.number("surface_layer", s.world.surface_layer);
    if (!(s.world.surface_layer >= 0.0)) {
      fail(source,
           r.field("surface_layer") + " must be >= 0 m, got " + number_text(s.world.surface_layer));
    }
    s.world.erp = r.number("erp", s.world.erp);
    if (!(s.world.erp > 0.0 && s.world.erp <= 1.0)) {
      fail(source, r.field("erp") + " must be in (0, 1], got " + number_text(s.world.erp));
    }
    s.world.cfm = r.number("cfm", s.world.cfm);
    if (!(s.world.cfm >= 0.0))
      fail(source, r.field("cfm") + " must be >= 0, got " + number_text(s.world.cfm));
    s.settle_speed = r.number("settle_speed", s.settle_speed);
    require_positive(source, r.field("settle_speed"), s.settle_speed, "m/s");
    r.finish();
  }

  if (const toml::table* t = top.subtable("actuation")) {
    TableReader r(*t, "actuation", source);
    const std::string mode = r.text("mode", "torque");
    if (mode == "torque") {
      s.actuation = Actuation::kTorque;
    } else if (mode == "velocity") {
      s.actuation = Actuation::kVelocityMotors;
    } else {
      fail(source, r.field("mode") + " must be 'torque' or 'velocity', got '" + mode + "'");
    }
    s.velocity_gain = r.number("velocity_gain", s.velocity_gain);
    require_positive(source, r.field("velocity_gain"), s.velocity_gain, "1/s");
    r.finish();
  }

  if (const toml::table* t = top.subtable("perturbation")) {
    TableReader r(*t, "perturbation", source);
    Perturbation& p = s.perturbation;
    p.joint_position_noise = r.number("joint_position_noise", p.joint_position_noise);
    if (!(p.joint_position_noise >= 0.0)) {
      fail(source, r.field("joint_position_noise") + " must be >= 0 rad, got " +
                       number_text(p.joint_position_noise));
    }
    p.joint_velocity_noise = r.number("joint_velocity_noise", p.joint_velocity_noise);
    if (!(p.joint_velocity_noise >= 0.0)) {
      fail(source, r.field("joint_velocity_noise") + " must be >= 0 rad/s, got " +
                       number_text(p.joint_velocity_noise));
    }
    const long delay = r.integer("actuation_delay", p.actuation_delay);
    if (delay < 0 || delay > 100) {
      fail(source, r.field("actuation_delay") + " must be in [0, 100] control periods, got " +
                       std::to_string(delay));
    }
    p.actuation_delay = static_cast<int>(delay);
    r.finish();
  }

  if (const toml::table* t = top.subtable("striker")) {
    TableReader r(*t, "striker", source);
    const std::string shape = r.text("shape", "block");
    if (shape == "block") {
      s.striker.shape = StrikerSpec::Shape::kBlock;
    } else if (shape == "sphere") {
      s.striker.shape = StrikerSpec::Shape::kSphere;
    } else {
      fail(source, r.field("shape") + " must be 'block' or 'sphere', got '" + shape + "'");
    }
    s.striker.size = r.vector3("size", s.striker.size);
    require_positive(source, r.field("size"), s.striker.size);
    s.striker.radius = r.number("radius", s.striker.radius);
    require_positive(source, r.field("radius"), s.striker.radius, "m");
    if (r.has("face_axis")) {
      const Eigen::Vector3d axis = r.vector3("face_axis", Eigen::Vector3d::Zero());
      if (s.striker.shape != StrikerSpec::Shape::kBlock) {
        fail(source, r.field("face_axis") + " is for a block striker (a sphere has no face)");
      }
      if (std::fabs(axis.norm() - 1.0) > 1e-6) {
        fail(source, r.field("face_axis") + " must be a unit vector in the tool frame, got norm " +
                         std::to_string(axis.norm()));
      }
      s.striker.face_axis = axis;
    }
    r.finish();
  }

  if (const toml::table* t = top.subtable("table")) {
    TableReader r(*t, "table", source);
    s.table.size = r.vector3("size", s.table.size);
    require_positive(source, r.field("size"), s.table.size);
    s.table.position = r.vector3("position", s.table.position);
    r.finish();
  }

  if (const toml::array* boxes = top.array_of_tables("box")) {
    for (std::size_t i = 0; i < boxes->size(); ++i) {
      TableReader r(*boxes->get(i)->as_table(), "box[" + std::to_string(i) + "]", source);
      BoxSpec b;
      b.size = r.vector3("size", b.size);
      require_positive(source, r.field("size"), b.size);
      b.position = r.vector3("position", b.position);
      b.mass = r.number("mass", b.mass);
      require_positive(source, r.field("mass"), b.mass, "kg");
      b.friction = r.number("friction", b.friction);
      if (!(b.friction >= 0.0))
        fail(source, r.field("friction") + " must be >= 0, got " + number_text(b.friction));
      b.restitution = r.number("restitution", b.restitution);
      if (!(b.restitution >= 0.0 && b.restitution <= 1.0)) {
        fail(source,
             r.field("restitution") + " must be in [0, 1], got " + number_text(b.restitution));
      }
      b.yaw = r.number("yaw", b.yaw);
      if (!std::isfinite(b.yaw) || std::fabs(b.yaw) > 4.0 * std::acos(-1.0)) {
        fail(source, r.field("yaw") + " must be a finite angle in [-4 pi, 4 pi] rad, got " +
                         number_text(b.yaw));
      }
      b.launch_velocity = r.vector3("launch_velocity", b.launch_velocity);
      b.launch_time = r.number("launch_time", b.launch_time);
      if (!(b.launch_time >= 0.0)) {
        fail(source, r.field("launch_time") + " must be >= 0 s, got " + number_text(b.launch_time));
      }
      r.finish();
      s.boxes.push_back(b);
    }
  }
  if (s.boxes.empty()) fail(source, "box: at least one [[box]] is needed");

  if (const toml::table* t = top.subtable("controller")) {
    TableReader r(*t, "controller", source);
    ControllerSpec& c = s.controller;
    c.mode = parse_mode(source, r.field("mode"), r.text("mode", "increasing_inertia"));
    const std::string motion = r.text("motion", "hit");
    if (motion == "hit") {
      c.motion = TaskMotion::kHit;
    } else if (motion == "reach") {
      c.motion = TaskMotion::kReach;
    } else {
      fail(source, r.field("motion") + " must be 'hit' or 'reach', got '" + motion + "'");
    }
    if (r.has("target")) c.target = r.vector3("target", Eigen::Vector3d::Zero());
    if (r.has("release_point"))
      c.release_point = r.vector3("release_point", Eigen::Vector3d::Zero());
    c.desired_inertia_matrix = r.matrix3("desired_inertia_matrix");
    if (c.desired_inertia_matrix) {
      if (const auto why = spd_violation(*c.desired_inertia_matrix)) {
        fail(source, r.field("desired_inertia_matrix") + ": " + *why);
      }
    } else if (c.mode == ControlMode::kInertiaQp) {
      fail(source, r.field("desired_inertia_matrix") +
                       " (3 rows of 3, SPD, kg) is required by mode 'inertia_qp'");
    }
    const long target = r.integer("target_box", 0);
    if (target < 0 || target >= static_cast<long>(s.boxes.size())) {
      fail(source, r.field("target_box") + " = " + std::to_string(target) +
                       " names no box (there are " + std::to_string(s.boxes.size()) + ")");
    }
    c.target_box = static_cast<int>(target);
    c.direction = r.vector3("direction", c.direction);
    if (!(c.direction.norm() > 1e-9)) fail(source, r.field("direction") + " must be non-zero");
    c.direction.normalize();
    const auto positive = [&](const char* key, double& value, const char* unit) {
      value = r.number(key, value);
      require_positive(source, r.field(key), value, unit);
    };
    const auto non_negative = [&](const char* key, double& value, const char* unit) {
      value = r.number(key, value);
      if (!(value >= 0.0))
        fail(source, r.field(key) + " must be >= 0 " + unit + ", got " + number_text(value));
    };
    positive("desired_flux", c.desired_flux, "m/s");
    if (r.has("object_mass")) {
      positive("object_mass", c.object_mass, "kg");
    } else {
      c.object_mass = s.boxes[static_cast<std::size_t>(c.target_box)].mass;
    }
    positive("baseline_speed", c.baseline_speed, "m/s");
    positive("desired_inertia", c.desired_inertia, "kg");
    const std::string impact = r.text("impact_inertia", "effective_mass");
    if (impact == "effective_mass") {
      c.impact_inertia = ImpactInertia::kEffectiveMass;
    } else if (impact == "directional") {
      c.impact_inertia = ImpactInertia::kDirectionalInertia;
    } else {
      fail(source, r.field("impact_inertia") + " must be 'effective_mass' or 'directional', got '" +
                       impact + "'");
    }
    positive("ds_rate", c.ds_rate, "1/s");
    positive("sigma", c.sigma, "sqrt(m)");
    const std::string form = r.text("ds_form", "exact_speed");
    if (form == "exact_speed") {
      c.ds_form = HittingDsForm::kExactSpeed;
    } else if (form == "paper") {
      c.ds_form = HittingDsForm::kPaper;
    } else if (form == "constant_speed") {
      c.ds_form = HittingDsForm::kConstantSpeed;
    } else {
      fail(source, r.field("ds_form") +
                       " must be 'exact_speed', 'paper' or 'constant_speed', got '" + form + "'");
    }
    non_negative("ds_tube", c.ds_tube, "m");
    c.qp_task_priority = r.boolean("qp_task_priority", c.qp_task_priority);
    c.limit_motion = r.boolean("limit_motion", c.limit_motion);
    non_negative("beta1", c.beta1, "1/s");
    non_negative("beta2", c.beta2, "");
    positive("face_alignment_rate", c.face_alignment_rate, "1/s");
    non_negative("post_impact_distance", c.post_impact_distance, "m");
    c.q_m_seed = r.numbers("q_m_seed", {});
    c.initial_q = r.numbers("initial_q", {});
    c.posture = r.numbers("posture", {});
    c.ready_q = r.numbers("ready_q", {});
    r.finish();
  } else {
    fail(source, "controller: the [controller] table is required (initial_q, q_m_seed at least)");
  }
  top.finish();
  return s;
}

void detail::check_scenario_layout(const Scenario& s) {
  const std::string& source = s.source;
  // On the table: a box may not reach into it (resting on it is fine).
  const Eigen::Vector3d tlo = s.table.position - 0.5 * s.table.size,
                        thi = s.table.position + 0.5 * s.table.size;
  for (std::size_t i = 0; i < s.boxes.size(); ++i) {
    const BoxSpec& b = s.boxes[i];
    const Eigen::Vector3d lo = b.position - 0.5 * b.size, hi = b.position + 0.5 * b.size;
    const bool over_table =
        lo.x() < thi.x() && hi.x() > tlo.x() && lo.y() < thi.y() && hi.y() > tlo.y();
    if (over_table && lo.z() < s.table.top() - 1e-9 && hi.z() > tlo.z()) {
      fail(source, "box[" + std::to_string(i) + "].position " + vector_text(b.position) +
                       " puts the box inside the table: its bottom z = " + number_text(lo.z()) +
                       " m is below the table top z = " + number_text(s.table.top()) + " m");
    }
  }
  if (s.controller.target_box < 0 || s.controller.target_box >= static_cast<int>(s.boxes.size())) {
    fail(source, "controller.target_box = " + std::to_string(s.controller.target_box) +
                     " names no box (there are " + std::to_string(s.boxes.size()) + ")");
  }
}

void check_scenario(const Scenario& s) {
  detail::check_scenario_layout(s);
  if (!ShippedRobots::contains(s.robot)) {
    fail(s.source, "robot '" + s.robot + "' is not one of " + ShippedRobots::names() +
                       " (a program simulating another robot reads the scenario with "
                       "parse_scenario<Robot> or load_scenario<Robot>)");
  }
  ShippedRobots::visit(s.robot, [&]<class Robot>(std::type_identity<Robot>) {
    detail::check_robot_fields<Robot>(s);
  });
}

std::string detail::scenario_text(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path.string() + ": cannot open the scenario file");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

Scenario load_scenario(const std::filesystem::path& path) {
  return parse_scenario(detail::scenario_text(path), path.string());
}

}  // namespace hitflux::sim
