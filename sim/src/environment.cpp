#include "hitflux/sim/environment.hpp"

#include <cmath>
#include <cstdarg>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace hitflux::sim {

namespace {

// Non-fatal ODE messages of the current thread since the last step.
thread_local std::vector<std::string> pending_messages;

std::string format_message(int errnum, const char* msg, va_list ap) {
  char buffer[1024];
  std::vsnprintf(buffer, sizeof buffer, msg, ap);
  return "ODE message " + std::to_string(errnum) + ": " + buffer;
}

void on_message(int errnum, const char* msg, va_list ap) {
  pending_messages.push_back(format_message(errnum, msg, ap));
}

void on_fatal(int errnum, const char* msg, va_list ap) {
  const std::string text = format_message(errnum, msg, ap);
  std::fprintf(stderr, "hitflux-sim: fatal %s\n", text.c_str());
  std::fflush(stderr);
  std::abort();
}

struct OdeLibrary {
  OdeLibrary() {
    dSetMessageHandler(on_message);
    dSetErrorHandler(on_fatal);
    dSetDebugHandler(on_fatal);
    if (!dInitODE2(0)) throw std::runtime_error("dInitODE2 failed");
  }
  ~OdeLibrary() { dCloseODE(); }
};

// Geom data word: role in the low two bits, box index above.
enum Role : std::uintptr_t { kTable = 0, kBox = 1, kStriker = 2 };
void* encode(Role role, int box = 0) {
  // NOLINTNEXTLINE(performance-no-int-to-ptr): a tag word in ODE's void* slot, never dereferenced.
  return reinterpret_cast<void*>(static_cast<std::uintptr_t>(box) << 2 | role);
}
Role role_of(dGeomID g) {
  return static_cast<Role>(reinterpret_cast<std::uintptr_t>(dGeomGetData(g)) & 3u);
}
int box_of(dGeomID g) {
  return static_cast<int>(reinterpret_cast<std::uintptr_t>(dGeomGetData(g)) >> 2);
}

Eigen::Vector3d point_velocity(dBodyID body, const dReal* point) {
  if (body == nullptr) return Eigen::Vector3d::Zero();
  dVector3 v;
  dBodyGetPointVel(body, point[0], point[1], point[2], v);
  return from_ode(v);
}

// m: a corner of a flat striker's face this close to the struck box face counts as touching it.
constexpr double kFaceContactTolerance = 1e-4;

// A flat striker's face nearly parallel to the box face it meets. ODE's box-box test returns
// only the points that penetrate in the step that first detects the contact, and that step's
// penetration is any fraction of v dt: a face a hundredth of a degree off square can meet the box
// at one corner, and the rigid impulse there spins the box. A real contact deforms by more than
// such a tilt across the face. So when all four corners of the striker face that looks at the box
// lie over the box's face and within kFaceContactTolerance of its plane, the contact points are
// those corners (on that plane, each with ODE's normal and its own depth, >= 0). Returns the
// number of points in `contact` (n when the face is not met that way; `contact` has room for 4).
int flat_face_contacts(dGeomID striker, dGeomID box, dContact* contact, int n) {
  if (n == 0 || dGeomGetClass(striker) != dBoxClass || dGeomGetClass(box) != dBoxClass) return n;
  // ODE's normal points from the box into the striker.
  const Eigen::Vector3d into_box = -from_ode(contact[0].geom.normal);
  const Eigen::Matrix3d Rb = from_ode_rotation(dGeomGetRotation(box));
  const Eigen::Matrix3d Rs = from_ode_rotation(dGeomGetRotation(striker));
  const Eigen::Vector3d pb = from_ode(dGeomGetPosition(box));
  const Eigen::Vector3d ps = from_ode(dGeomGetPosition(striker));
  dVector3 box_lengths, striker_lengths;
  dGeomBoxGetLengths(box, box_lengths);
  dGeomBoxGetLengths(striker, striker_lengths);
  int k = 0, m = 0;  // the box axis and the striker axis closest to the normal
  for (int i = 1; i < 3; ++i) {
    if (std::fabs(Rb.col(i).dot(into_box)) > std::fabs(Rb.col(k).dot(into_box))) k = i;
    if (std::fabs(Rs.col(i).dot(into_box)) > std::fabs(Rs.col(m).dot(into_box))) m = i;
  }
  // u from the struck face into the box; w the striker face's outward normal.
  const Eigen::Vector3d u = (Rb.col(k).dot(into_box) > 0.0 ? 1.0 : -1.0) * Rb.col(k);
  const Eigen::Vector3d w = (Rs.col(m).dot(into_box) > 0.0 ? 1.0 : -1.0) * Rs.col(m);
  const int a = (m + 1) % 3, b = (m + 2) % 3;
  dContact face[4];
  for (int c = 0; c < 4; ++c) {
    const Eigen::Vector3d corner = ps + 0.5 * striker_lengths[m] * w +
                                   (c & 1 ? 0.5 : -0.5) * striker_lengths[a] * Rs.col(a) +
                                   (c & 2 ? 0.5 : -0.5) * striker_lengths[b] * Rs.col(b);
    const Eigen::Vector3d local = corner - pb;
    const double depth = local.dot(u) + 0.5 * box_lengths[k];
    if (depth < -kFaceContactTolerance) return n;
    for (int i = 0; i < 3; ++i) {
      if (i != k && std::fabs(local.dot(Rb.col(i))) > 0.5 * box_lengths[i]) return n;
    }
    const Eigen::Vector3d on_face = corner - depth * u;
    face[c] = contact[0];
    face[c].geom.pos[0] = on_face.x();
    face[c].geom.pos[1] = on_face.y();
    face[c].geom.pos[2] = on_face.z();
    face[c].geom.depth = std::fmax(depth, 0.0);
  }
  for (int c = 0; c < 4; ++c) contact[c] = face[c];
  return 4;
}

}  // namespace

void ensure_ode_initialised() {
  static OdeLibrary library;
  dAllocateODEDataForThread(dAllocateMaskAll);
}

void to_ode_rotation(const Eigen::Matrix3d& R, dMatrix3 out) {
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) out[4 * i + j] = R(i, j);
    out[4 * i + 3] = 0.0;
  }
}

Eigen::Matrix3d from_ode_rotation(const dReal* R) {
  Eigen::Matrix3d out;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) out(i, j) = R[4 * i + j];
  }
  return out;
}

Environment::Environment(const WorldSettings& settings) : settings_(settings) {
  ensure_ode_initialised();
  dRandSetSeed(settings.seed);
  world_ = dWorldCreate();
  dWorldSetGravity(world_, settings.gravity.x(), settings.gravity.y(), settings.gravity.z());
  dWorldSetERP(world_, settings.erp);
  dWorldSetCFM(world_, settings.cfm);
  dWorldSetContactSurfaceLayer(world_, settings.surface_layer);
  threading_ = dThreadingAllocateSelfThreadedImplementation();
  dWorldSetStepThreadingImplementation(world_, dThreadingImplementationGetFunctions(threading_),
                                       threading_);
  space_ = dSimpleSpaceCreate(nullptr);
  contact_group_ = dJointGroupCreate(0);
}

Environment::~Environment() {
  dJointGroupDestroy(contact_group_);
  dSpaceDestroy(space_);
  dWorldDestroy(world_);
  dThreadingFreeImplementation(threading_);
}

void Environment::add_table(const TableSpec& table) {
  if (table_geom_ != nullptr) throw std::logic_error("Environment::add_table: the table exists");
  table_ = table;
  table_geom_ = dCreateBox(space_, table.size.x(), table.size.y(), table.size.z());
  dGeomSetPosition(table_geom_, table.position.x(), table.position.y(), table.position.z());
  dGeomSetData(table_geom_, encode(kTable));
}

int Environment::add_box(const BoxSpec& spec) {
  const int index = static_cast<int>(boxes_.size());
  Box box{spec, dBodyCreate(world_),
          dCreateBox(space_, spec.size.x(), spec.size.y(), spec.size.z())};
  dMass m;
  dMassSetBoxTotal(&m, spec.mass, spec.size.x(), spec.size.y(), spec.size.z());
  dBodySetMass(box.body, &m);
  dBodySetPosition(box.body, spec.position.x(), spec.position.y(), spec.position.z());
  dMatrix3 rotation;
  dRFromAxisAndAngle(rotation, 0.0, 0.0, 1.0, spec.yaw);
  dBodySetRotation(box.body, rotation);
  dBodySetAutoDisableFlag(box.body, 0);
  dGeomSetBody(box.geom, box.body);
  dGeomSetData(box.geom, encode(kBox, index));
  boxes_.push_back(box);
  return index;
}

void Environment::set_striker(dGeomID geom) {
  striker_ = geom;
  dGeomSetData(geom, encode(kStriker));
}

BoxState Environment::box_state(int index) const {
  const dBodyID b = boxes_.at(static_cast<std::size_t>(index)).body;
  const dReal* q = dBodyGetQuaternion(b);  // ODE order: w, x, y, z
  return {from_ode(dBodyGetPosition(b)), from_ode(dBodyGetLinearVel(b)),
          from_ode(dBodyGetAngularVel(b)), Eigen::Quaterniond(q[0], q[1], q[2], q[3])};
}

void Environment::set_box_velocity(int index, const Eigen::Vector3d& v) {
  dBodySetLinearVel(boxes_.at(static_cast<std::size_t>(index)).body, v.x(), v.y(), v.z());
}

void Environment::near_callback(void* self, dGeomID a, dGeomID b) {
  static_cast<Environment*>(self)->collide_pair(a, b);
}

void Environment::add_contact(dContact& contact, dBodyID a, dBodyID b) {
  const dJointID j = dJointCreateContact(world_, contact_group_, &contact);
  dJointAttach(j, a, b);
}

void Environment::collide_pair(dGeomID a, dGeomID b) {
  Role ra = role_of(a), rb = role_of(b);
  // Only box-table, box-box and striker-box pairs touch; order them so that a
  // box is always `b` when the other geom is the table or the striker.
  if (ra == kBox && rb != kBox) {
    std::swap(a, b);
    std::swap(ra, rb);
  }
  if (rb != kBox) return;
  constexpr int kMaxContacts = 8;
  dContact contact[kMaxContacts];
  int n = dCollide(a, b, kMaxContacts, &contact[0].geom, sizeof(dContact));
  if (n == 0) return;
  if (ra == kStriker) n = flat_face_contacts(a, b, contact, n);
  const dBodyID body_a = dGeomGetBody(a), body_b = dGeomGetBody(b);
  const BoxSpec& box_b = boxes_[static_cast<std::size_t>(box_of(b))].spec;
  if (ra == kStriker) {
    // The paper's impact (Section III-B): negligible tangential impulse,
    // restitution e along the normal (eq. 29).
    Eigen::Vector3d point = Eigen::Vector3d::Zero(), normal = Eigen::Vector3d::Zero();
    for (int i = 0; i < n; ++i) {
      contact[i].surface.mode = dContactBounce;
      contact[i].surface.mu = 0.0;
      contact[i].surface.bounce = box_b.restitution;
      contact[i].surface.bounce_vel = 0.0;
      const dJointID joint = dJointCreateContact(world_, contact_group_, &contact[i]);
      dJointAttach(joint, body_a, body_b);
      if (striker_feedback_count_ < static_cast<int>(striker_feedback_.size())) {
        dJointSetFeedback(joint,
                          &striker_feedback_[static_cast<std::size_t>(striker_feedback_count_++)]);
      }
      point += from_ode(contact[i].geom.pos);
      // ODE's normal points from the second geom (the box) into the first.
      normal -= from_ode(contact[i].geom.normal);
    }
    if (!contacts_.striker_box) {
      contacts_.striker_box = true;
      contacts_.box = box_of(b);
      contacts_.points = n;
      contacts_.point = point / n;
      contacts_.normal = normal.normalized();
    }
    return;
  }
  const double mu =
      ra == kTable
          ? box_b.friction
          : std::fmin(box_b.friction, boxes_[static_cast<std::size_t>(box_of(a))].spec.friction);
  for (int i = 0; i < n; ++i) {
    dSurfaceParameters& s = contact[i].surface;
    // Friction proportional to the normal force (Coulomb), its first axis
    // along the slip so the pyramid does not cut the cone short.
    s.mode = dContactApprox1 | dContactFDir1;
    s.mu = mu;
    const Eigen::Vector3d n_hat = from_ode(contact[i].geom.normal);
    Eigen::Vector3d slip =
        point_velocity(body_a, contact[i].geom.pos) - point_velocity(body_b, contact[i].geom.pos);
    slip -= slip.dot(n_hat) * n_hat;
    if (slip.norm() > 1e-9) {
      slip.normalize();
    } else {
      dVector3 n_ode = {n_hat.x(), n_hat.y(), n_hat.z(), 0.0}, p, q;
      dPlaneSpace(n_ode, p, q);
      slip = from_ode(p);
    }
    contact[i].fdir1[0] = slip.x();
    contact[i].fdir1[1] = slip.y();
    contact[i].fdir1[2] = slip.z();
    add_contact(contact[i], body_a, body_b);
  }
}

void Environment::step(double dt) {
  contacts_ = StepContacts{};
  striker_feedback_count_ = 0;
  dSpaceCollide(space_, this, &Environment::near_callback);
  dWorldStep(world_, dt);
  for (int i = 0; i < striker_feedback_count_; ++i) {
    contacts_.striker_force += from_ode(striker_feedback_[static_cast<std::size_t>(i)].f1);
  }
  dJointGroupEmpty(contact_group_);
  if (!pending_messages.empty()) {
    std::string text = pending_messages.front();
    pending_messages.clear();
    throw std::runtime_error(text);
  }
}

}  // namespace hitflux::sim
