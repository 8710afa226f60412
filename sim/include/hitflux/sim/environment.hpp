// The ODE world the arm hits in: a static table, free boxes, one striker geom
// (the hitting block), and the contact model the notes in
// shared/reference/ode-notes.md call for: dWorldStep, a contact surface layer
// so that restitution below the contact ERP is honoured (eq. 29), friction
// proportional to the normal force with its first direction along the slip.
#pragma once

#include <array>

#include <ode/ode.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace hitflux::sim {

/// Initialises ODE once per process (dInitODE2) and installs message handlers:
/// non-fatal ODE messages (e.g. "LCP internal error") are collected and
/// Environment::step throws them; fatal ones are printed before ODE aborts.
void ensure_ode_initialised();

struct WorldSettings {
  Eigen::Vector3d gravity{0.0, 0.0, -9.81};  ///< m/s^2
  /// m: contacts sink this deep before being corrected; >= v_max dt keeps the
  /// ERP separation target below e v at first contact.
  double surface_layer = 0.004;
  double erp = 0.2;
  double cfm = 1e-9;
  unsigned long seed = 0;  ///< dRandSetSeed before the run
};

struct TableSpec {
  Eigen::Vector3d size{1.6, 1.2, 0.05};       ///< m, x y z
  Eigen::Vector3d position{1.0, 0.0, 0.175};  ///< m, centre
  double top() const { return position.z() + 0.5 * size.z(); }
};

struct BoxSpec {
  Eigen::Vector3d size{0.1, 0.1, 0.1};       ///< m
  Eigen::Vector3d position{0.6, 0.0, 0.25};  ///< m, centre
  double yaw = 0.0;                          ///< rad, rotation about the world z axis
  double mass = 0.4;                         ///< kg
  double friction = 0.3;                     ///< Coulomb mu against the table
  double restitution = 0.5;                  ///< e against the striker (eq. 29)
  /// Velocity (m/s) the box is given at launch_time (s): a box sent towards the
  /// arm, as in the interception experiment (Section IX-B). Zero: at rest.
  Eigen::Vector3d launch_velocity = Eigen::Vector3d::Zero();
  double launch_time = 0.0;
};

struct BoxState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  ///< body to world
};

/// What touched during the last step.
struct StepContacts {
  bool striker_box = false;
  int box = -1;                                      ///< index of the box the striker touched
  Eigen::Vector3d point = Eigen::Vector3d::Zero();   ///< mean contact point, m
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  ///< mean normal, from striker to box
  int points = 0;
  /// Force of the boxes on the striker (N, world frame), summed over the contacts.
  Eigen::Vector3d striker_force = Eigen::Vector3d::Zero();
};

class Environment {
 public:
  explicit Environment(const WorldSettings& settings);
  ~Environment();
  Environment(const Environment&) = delete;
  Environment& operator=(const Environment&) = delete;

  dWorldID world() const { return world_; }
  dSpaceID space() const { return space_; }

  void add_table(const TableSpec& table);
  /// Returns the box index.
  int add_box(const BoxSpec& box);
  /// Marks `geom` (attached to a body) as the striker; it collides with the
  /// boxes only, frictionless, with each box's restitution.
  void set_striker(dGeomID geom);

  /// One physics step of dt seconds: collision, dWorldStep, contact bookkeeping.
  void step(double dt);
  const StepContacts& contacts() const { return contacts_; }

  int box_count() const { return static_cast<int>(boxes_.size()); }
  BoxState box_state(int index) const;
  void set_box_velocity(int index, const Eigen::Vector3d& velocity);
  const BoxSpec& box_spec(int index) const {
    return boxes_.at(static_cast<std::size_t>(index)).spec;
  }
  const TableSpec& table() const { return table_; }

 private:
  struct Box {
    BoxSpec spec;
    dBodyID body;
    dGeomID geom;
  };
  static void near_callback(void* self, dGeomID a, dGeomID b);
  void collide_pair(dGeomID a, dGeomID b);
  void add_contact(dContact& contact, dBodyID a, dBodyID b);

  WorldSettings settings_;
  dWorldID world_ = nullptr;
  dSpaceID space_ = nullptr;
  dJointGroupID contact_group_ = nullptr;
  /// Per world: ODE's default threading implementation is one process-wide
  /// object, which aborts when two worlds step at once on different threads.
  dThreadingImplementationID threading_ = nullptr;
  TableSpec table_;
  dGeomID table_geom_ = nullptr;
  std::vector<Box> boxes_;
  dGeomID striker_ = nullptr;
  StepContacts contacts_;
  /// ODE writes the striker contacts' forces here during dWorldStep.
  std::array<dJointFeedback, 16> striker_feedback_{};
  int striker_feedback_count_ = 0;
};

/// Row-major 3 x 3 rotation to ODE's 3 x 4 layout and back.
void to_ode_rotation(const Eigen::Matrix3d& R, dMatrix3 out);
Eigen::Matrix3d from_ode_rotation(const dReal* R);
inline Eigen::Vector3d from_ode(const dReal* v) { return {v[0], v[1], v[2]}; }

}  // namespace hitflux::sim
