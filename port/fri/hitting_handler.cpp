// The handler hitflux-fri-client runs on an iiwa 7: the hitting controller
// through the safety guard (port::ControllerCycle), configured from
// --handler-config, a comma-separated list of key=value (vectors as a:b:c):
//   mode=ik|increasing|specific|qp|baseline  (default increasing)
//   hit_point=x:y:z (m, default 0.75:0:0.25)  direction=x:y:z (default 1:0:0)
//   flux=F (m/s, 0.6)  mass=M (kg, 0.4)  inertia=L (kg, 6; specific)
//   inertia_matrix=9 values, row by row (kg; the desired SPD translational
//     task inertia of the inertia QP, eq. 24; default diag(4, 3, 2))
//   speed=S (m/s, 1; baseline)  q_m_seed=7 values (rad)  command_mode=position|torque
//   velocity_gain=K (1/s, torque mode)  contact_torque=T (N m)
// Every bad key or value is rejected with its name (setup code).
#include <cstdlib>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "hitflux/inertia_metrics.hpp"
#include "hitflux/port/controller_cycle.hpp"
#include "hitflux/port/fri_client_handler.hpp"
#include "hitflux/robots/iiwa7.hpp"

namespace hitflux::port {
namespace {

using Robot = robots::iiwa7::Robot;

std::vector<double> numbers(const std::string& key, const std::string& value, std::size_t count) {
  std::vector<double> out;
  std::stringstream in(value);
  std::string item;
  while (std::getline(in, item, ':')) {
    char* end = nullptr;
    const double x = std::strtod(item.c_str(), &end);
    if (item.empty() || end == item.c_str() || *end != '\0' || !std::isfinite(x)) {
      throw std::invalid_argument("--handler-config " + key + "=" + value + ": '" + item +
                                  "' is not a finite number");
    }
    out.push_back(x);
  }
  if (out.size() != count) {
    throw std::invalid_argument("--handler-config " + key + "=" + value + ": expected " +
                                std::to_string(count) + " value(s), got " +
                                std::to_string(out.size()));
  }
  return out;
}

/// Owns the model, the controller and the cycle (the model must outlive both).
class HittingHandler final : public CycleHandler<7> {
 public:
  HittingHandler(const HittingControllerConfig<Robot>& config, ClientCommandMode mode,
                 const ControllerCycleConfig& cycle_config, double sample_time)
      : controller_(model_) {
    if (const ConfigureResult r = controller_.configure(config); !r.succeeded()) {
      throw std::invalid_argument(r.message());
    }
    cycle_ = std::make_unique<ControllerCycle<Robot>>(
        controller_, guard_config_from(model_, sample_time, mode), cycle_config);
  }
  void on_session_change(SessionState from, SessionState to) noexcept override {
    cycle_->on_session_change(from, to);
  }
  CycleStatus on_cycle(const RobotSample<7>& sample, RobotCommand<7>& command) noexcept override {
    return cycle_->on_cycle(sample, command);
  }

 private:
  const Model<Robot> model_;
  HittingController<Robot> controller_;
  std::unique_ptr<ControllerCycle<Robot>> cycle_;
};

}  // namespace

std::unique_ptr<CycleHandler<7>> make_fri_client_handler(const FriClientHandlerOptions& options) {
  HittingControllerConfig<Robot> config;
  config.mode = ControlMode::kIncreasingInertia;
  config.hit_point = Eigen::Vector3d(0.75, 0.0, 0.25);
  config.direction = Eigen::Vector3d::UnitX();
  config.q_m_seed << 0.0, 1.0, 0.0, -1.4, 0.0, -0.8, 0.0;
  // The inertia QP's default target: a task inertia that grows along the hit direction x.
  config.desired_inertia_matrix = Eigen::Matrix3d(Eigen::Vector3d(4.0, 3.0, 2.0).asDiagonal());
  ClientCommandMode mode = ClientCommandMode::kPosition;
  ControllerCycleConfig cycle_config;
  std::stringstream in(options.config);
  std::string pair;
  while (std::getline(in, pair, ',')) {
    const auto eq = pair.find('=');
    if (eq == std::string::npos) {
      throw std::invalid_argument("--handler-config: '" + pair + "' is not key=value");
    }
    const std::string key = pair.substr(0, eq), value = pair.substr(eq + 1);
    auto scalar = [&] { return numbers(key, value, 1)[0]; };
    auto vector3 = [&] {
      const auto v = numbers(key, value, 3);
      return Eigen::Vector3d(v[0], v[1], v[2]);
    };
    if (key == "mode") {
      if (value == "ik")
        config.mode = ControlMode::kInverseKinematics;
      else if (value == "increasing")
        config.mode = ControlMode::kIncreasingInertia;
      else if (value == "specific")
        config.mode = ControlMode::kSpecificInertia;
      else if (value == "qp")
        config.mode = ControlMode::kInertiaQp;
      else if (value == "baseline")
        config.mode = ControlMode::kHighSpeedBaseline;
      else
        throw std::invalid_argument("--handler-config mode=" + value +
                                    ": expected ik, increasing, specific, qp or baseline");
    } else if (key == "hit_point") {
      config.hit_point = vector3();
    } else if (key == "direction") {
      config.direction = vector3();
    } else if (key == "flux") {
      config.desired_flux = scalar();
    } else if (key == "mass") {
      config.object_mass = scalar();
    } else if (key == "inertia") {
      config.desired_inertia = scalar();
    } else if (key == "inertia_matrix") {
      const auto v = numbers(key, value, 9);
      Eigen::Matrix3d inertia;
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) inertia(r, c) = v[static_cast<std::size_t>(3 * r + c)];
      if (const auto why = spd_violation(inertia)) {
        throw std::invalid_argument("--handler-config inertia_matrix=" + value +
                                    ": not a symmetric positive definite inertia (" + *why + ")");
      }
      config.desired_inertia_matrix = inertia;
    } else if (key == "speed") {
      config.baseline_speed = scalar();
    } else if (key == "q_m_seed") {
      const auto v = numbers(key, value, 7);
      for (int i = 0; i < 7; ++i) config.q_m_seed(i) = v[static_cast<std::size_t>(i)];
    } else if (key == "command_mode") {
      if (value == "position")
        mode = ClientCommandMode::kPosition;
      else if (value == "torque")
        mode = ClientCommandMode::kTorque;
      else
        throw std::invalid_argument("--handler-config command_mode=" + value +
                                    ": expected position or torque");
    } else if (key == "velocity_gain") {
      cycle_config.velocity_gain = scalar();
    } else if (key == "contact_torque") {
      cycle_config.contact_torque = scalar();
    } else {
      throw std::invalid_argument("--handler-config: unknown key '" + key + "'");
    }
  }
  // FRI's fastest period; the guard's step limit is per period (v_max Ts).
  return std::make_unique<HittingHandler>(config, mode, cycle_config, 0.001);
}

}  // namespace hitflux::port
