// chairlift_bullet.cpp -- implementation of the extern "C" shim (see the header).
// Mechanism only: the Rust side decides every number (masses, gains, limits).
#include "chairlift_bullet.h"

#include <btBulletDynamicsCommon.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointMotor.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include <cmath>
#include <new>
#include <vector>

// The Rust side passes double arrays straight through as btScalar. Building
// against the single-precision library would be undefined behaviour, so refuse.
static_assert(sizeof(btScalar) == sizeof(double),
              "chairlift's shim must be built against double-precision Bullet (bullet-float64)");

namespace {

enum ObjectKind { OBJ_RIGID = 1, OBJ_LINK = 2 };

struct MultiBodyEntry {
  btMultiBody* mb = nullptr;
  bool finalized = false;
  std::vector<btMultiBodyLinkCollider*> colliders;  // index link+1, may be null
};

struct MotorEntry {
  btMultiBodyJointMotor* motor = nullptr;
};

bool is_fin(double x) { return std::isfinite(x); }
bool finite_n(const double* p, int n) {
  if (!p) return false;
  for (int i = 0; i < n; ++i)
    if (!is_fin(p[i])) return false;
  return true;
}

btTransform to_transform(const double* p) {
  btQuaternion q(p[3], p[4], p[5], p[6]);
  q.normalize();
  return btTransform(q, btVector3(p[0], p[1], p[2]));
}

void from_transform(const btTransform& t, double* p) {
  const btVector3& o = t.getOrigin();
  btQuaternion q = t.getRotation();
  p[0] = o.x(); p[1] = o.y(); p[2] = o.z();
  p[3] = q.x(); p[4] = q.y(); p[5] = q.z(); p[6] = q.w();
}

bool valid_pose(const double* p) {
  if (!finite_n(p, 7)) return false;
  double n = p[3] * p[3] + p[4] * p[4] + p[5] * p[5] + p[6] * p[6];
  return n > 1e-12;
}

}  // namespace

struct ClWorld {
  btDefaultCollisionConfiguration* config = nullptr;
  btCollisionDispatcher* dispatcher = nullptr;
  btBroadphaseInterface* broadphase = nullptr;
  btMultiBodyConstraintSolver* solver = nullptr;
  btMultiBodyDynamicsWorld* world = nullptr;
  std::vector<btCollisionShape*> shapes;
  std::vector<bool> shape_is_plane;
  std::vector<btCollisionObject*> objects;  // rigid bodies and link colliders
  std::vector<btRigidBody*> rigid_of_object;  // null for link colliders
  std::vector<btMotionState*> motion_states;
  std::vector<MultiBodyEntry> multibodies;
  std::vector<MotorEntry> motors;
  std::vector<btMultiBodyConstraint*> constraints;  // motors and limits, owned
  btCollisionShape* placeholder = nullptr;  // owned through `shapes`

  ClWorld() {
    config = new btDefaultCollisionConfiguration();
    dispatcher = new btCollisionDispatcher(config);
    broadphase = new btDbvtBroadphase();
    solver = new btMultiBodyConstraintSolver();
    world = new btMultiBodyDynamicsWorld(dispatcher, broadphase, solver, config);
    world->setGravity(btVector3(0, 0, -9.81));
    world->getSolverInfo().m_numIterations = 50;
    // Two friction directions per contact point: with Bullet's default single
    // direction (along the sliding velocity, arbitrary at rest) a squeezed object
    // creeps under a load perpendicular to it. (Remaining creep at 1.5-2x the
    // Coulomb margin is a spin about the pad normal; see
    // cl_object_set_spinning_friction and sim/src/physics/gripper.rs.)
    world->getSolverInfo().m_solverMode |= SOLVER_USE_2_FRICTION_DIRECTIONS | SOLVER_ENABLE_FRICTION_DIRECTION_CACHING | SOLVER_DISABLE_VELOCITY_DEPENDENT_FRICTION_DIRECTION;
  }

  ~ClWorld() {
    for (btMultiBodyConstraint* c : constraints) {
      world->removeMultiBodyConstraint(c);
      delete c;
    }
    for (MultiBodyEntry& e : multibodies) {
      if (e.finalized) world->removeMultiBody(e.mb);
    }
    for (size_t i = 0; i < objects.size(); ++i) {
      btCollisionObject* o = objects[i];
      if (rigid_of_object[i]) world->removeRigidBody(rigid_of_object[i]);
      else if (o->getBroadphaseHandle()) world->removeCollisionObject(o);
      delete o;
    }
    for (btMotionState* m : motion_states) delete m;
    for (MultiBodyEntry& e : multibodies) delete e.mb;
    for (btCollisionShape* s : shapes) delete s;
    delete world;
    delete solver;
    delete broadphase;
    delete dispatcher;
    delete config;
  }

  bool shape_ok(int s) const { return s >= 0 && s < (int)shapes.size(); }
  bool object_ok(int o) const { return o >= 0 && o < (int)objects.size(); }
  bool mb_ok(int m) const { return m >= 0 && m < (int)multibodies.size(); }
  bool link_ok(int m, int link) const {
    return mb_ok(m) && link >= -1 && link < multibodies[m].mb->getNumLinks();
  }
  bool joint_ok(int m, int link) const {
    return mb_ok(m) && link >= 0 && link < multibodies[m].mb->getNumLinks();
  }
  bool motor_ok(int i) const { return i >= 0 && i < (int)motors.size(); }

  int add_shape(btCollisionShape* s, bool plane = false) {
    shapes.push_back(s);
    shape_is_plane.push_back(plane);
    return (int)shapes.size() - 1;
  }
};

#define GUARD_BEGIN try {
#define GUARD_END \
  }               \
  catch (const std::bad_alloc&) { return CL_ERR_ALLOC; } \
  catch (...) { return CL_ERR_STATE; }
#define CHECK_WORLD \
  if (!w) return CL_ERR_BAD_WORLD;

extern "C" {

int cl_scalar_size(void) { return (int)sizeof(btScalar); }

ClWorld* cl_world_new(void) {
  try {
    return new ClWorld();
  } catch (...) {
    return nullptr;
  }
}

void cl_world_free(ClWorld* w) { delete w; }

int cl_world_set_gravity(ClWorld* w, double gx, double gy, double gz) {
  CHECK_WORLD
  if (!is_fin(gx) || !is_fin(gy) || !is_fin(gz)) return CL_ERR_BAD_ARGUMENT;
  w->world->setGravity(btVector3(gx, gy, gz));
  return CL_OK;
}

int cl_world_set_solver_iterations(ClWorld* w, int iterations) {
  CHECK_WORLD
  if (iterations < 1 || iterations > 10000) return CL_ERR_BAD_ARGUMENT;
  w->world->getSolverInfo().m_numIterations = iterations;
  return CL_OK;
}

int cl_world_step(ClWorld* w, double dt, int n_steps) {
  CHECK_WORLD
  if (!is_fin(dt) || dt <= 0 || dt > 0.1 || n_steps < 0) return CL_ERR_BAD_ARGUMENT;
  GUARD_BEGIN
  for (int i = 0; i < n_steps; ++i) {
    // maxSubSteps = 0: exactly one internal step of dt, no interpolation.
    w->world->stepSimulation(dt, 0, dt);
  }
  return CL_OK;
  GUARD_END
}

int cl_shape_box(ClWorld* w, double hx, double hy, double hz, double margin) {
  CHECK_WORLD
  if (!(hx > 0 && hy > 0 && hz > 0) || !is_fin(hx) || !is_fin(hy) || !is_fin(hz)) return CL_ERR_BAD_ARGUMENT;
  if (!(margin >= 0) || margin > std::min(hx, std::min(hy, hz))) return CL_ERR_BAD_ARGUMENT;
  GUARD_BEGIN
  btBoxShape* s = new btBoxShape(btVector3(hx, hy, hz));
  s->setMargin(margin);  // a box's margin lies inside its extents
  return w->add_shape(s);
  GUARD_END
}

int cl_shape_cylinder_z(ClWorld* w, double radius, double half_height, double margin) {
  CHECK_WORLD
  if (!(radius > 0 && half_height > 0) || !is_fin(radius) || !is_fin(half_height)) return CL_ERR_BAD_ARGUMENT;
  if (!(margin >= 0) || margin > std::min(radius, half_height)) return CL_ERR_BAD_ARGUMENT;
  GUARD_BEGIN
  btCylinderShapeZ* s = new btCylinderShapeZ(btVector3(radius, radius, half_height));
  s->setMargin(margin);
  return w->add_shape(s);
  GUARD_END
}

int cl_shape_convex_hull(ClWorld* w, const double* xyz, int n_points, double margin) {
  CHECK_WORLD
  if (n_points < 4 || !finite_n(xyz, 3 * n_points) || !(margin >= 0) || !is_fin(margin)) return CL_ERR_BAD_ARGUMENT;
  GUARD_BEGIN
  btConvexHullShape* s = new btConvexHullShape();
  for (int i = 0; i < n_points; ++i) s->addPoint(btVector3(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]), false);
  s->recalcLocalAabb();
  // The hull's margin is added outside its points; the Rust side shrinks the
  // points by the margin where that matters.
  s->setMargin(margin);
  return w->add_shape(s);
  GUARD_END
}

int cl_shape_plane(ClWorld* w, double nx, double ny, double nz, double offset) {
  CHECK_WORLD
  double n = std::sqrt(nx * nx + ny * ny + nz * nz);
  if (!is_fin(n) || n < 1e-9 || !is_fin(offset)) return CL_ERR_BAD_ARGUMENT;
  GUARD_BEGIN
  return w->add_shape(new btStaticPlaneShape(btVector3(nx / n, ny / n, nz / n), offset), true);
  GUARD_END
}

int cl_shape_compound(ClWorld* w, const int* children, const double* poses, int n_children) {
  CHECK_WORLD
  if (n_children < 1 || !children || !poses) return CL_ERR_BAD_ARGUMENT;
  for (int i = 0; i < n_children; ++i) {
    if (!w->shape_ok(children[i])) return CL_ERR_BAD_HANDLE;
    if (w->shape_is_plane[children[i]]) return CL_ERR_BAD_ARGUMENT;
    if (w->shapes[children[i]]->isCompound()) return CL_ERR_BAD_ARGUMENT;
    if (!valid_pose(poses + 7 * i)) return CL_ERR_BAD_ARGUMENT;
  }
  GUARD_BEGIN
  btCompoundShape* s = new btCompoundShape();
  for (int i = 0; i < n_children; ++i) s->addChildShape(to_transform(poses + 7 * i), w->shapes[children[i]]);
  return w->add_shape(s);
  GUARD_END
}

int cl_rigid_new(ClWorld* w, int shape, double mass, const double* inertia3, const double* pose7) {
  CHECK_WORLD
  if (!w->shape_ok(shape)) return CL_ERR_BAD_HANDLE;
  if (!is_fin(mass) || mass < 0 || !finite_n(inertia3, 3) || !valid_pose(pose7)) return CL_ERR_BAD_ARGUMENT;
  if (mass > 0 && !(inertia3[0] > 0 && inertia3[1] > 0 && inertia3[2] > 0)) return CL_ERR_BAD_ARGUMENT;
  if (mass > 0 && w->shape_is_plane[shape]) return CL_ERR_BAD_ARGUMENT;
  GUARD_BEGIN
  btDefaultMotionState* ms = new btDefaultMotionState(to_transform(pose7));
  w->motion_states.push_back(ms);
  btVector3 inertia = mass > 0 ? btVector3(inertia3[0], inertia3[1], inertia3[2]) : btVector3(0, 0, 0);
  btRigidBody::btRigidBodyConstructionInfo info(mass, ms, w->shapes[shape], inertia);
  btRigidBody* body = new btRigidBody(info);
  body->setDamping(0.0, 0.0);  // also pins the link to the double build: setDamping(double,double)
  body->setActivationState(DISABLE_DEACTIVATION);
  int id = (int)w->objects.size();
  body->setUserIndex(id);
  body->setUserIndex2(OBJ_RIGID);
  w->objects.push_back(body);
  w->rigid_of_object.push_back(body);
  w->world->addRigidBody(body);
  return id;
  GUARD_END
}

int cl_rigid_pose(ClWorld* w, int object, double* pose7) {
  CHECK_WORLD
  if (!w->object_ok(object) || !w->rigid_of_object[object]) return CL_ERR_BAD_HANDLE;
  if (!pose7) return CL_ERR_BAD_ARGUMENT;
  from_transform(w->rigid_of_object[object]->getCenterOfMassTransform(), pose7);
  return CL_OK;
}

int cl_rigid_velocity(ClWorld* w, int object, double* lin3, double* ang3) {
  CHECK_WORLD
  if (!w->object_ok(object) || !w->rigid_of_object[object]) return CL_ERR_BAD_HANDLE;
  if (!lin3 || !ang3) return CL_ERR_BAD_ARGUMENT;
  btRigidBody* b = w->rigid_of_object[object];
  const btVector3& v = b->getLinearVelocity();
  const btVector3& a = b->getAngularVelocity();
  for (int i = 0; i < 3; ++i) { lin3[i] = v[i]; ang3[i] = a[i]; }
  return CL_OK;
}

int cl_mb_new(ClWorld* w, int n_links, double base_mass, const double* base_inertia3, int fixed_base,
              const double* base_pose7) {
  CHECK_WORLD
  if (n_links < 0 || n_links > 256 || !is_fin(base_mass) || base_mass <= 0 || !finite_n(base_inertia3, 3) ||
      !valid_pose(base_pose7))
    return CL_ERR_BAD_ARGUMENT;
  if (!(base_inertia3[0] > 0 && base_inertia3[1] > 0 && base_inertia3[2] > 0)) return CL_ERR_BAD_ARGUMENT;
  GUARD_BEGIN
  btMultiBody* mb = new btMultiBody(n_links, base_mass, btVector3(base_inertia3[0], base_inertia3[1], base_inertia3[2]),
                                    fixed_base != 0, false);
  mb->setBaseWorldTransform(to_transform(base_pose7));
  mb->setHasSelfCollision(false);
  mb->setLinearDamping(0.0);
  mb->setAngularDamping(0.0);
  MultiBodyEntry e;
  e.mb = mb;
  e.colliders.assign(n_links + 1, nullptr);
  w->multibodies.push_back(e);
  return (int)w->multibodies.size() - 1;
  GUARD_END
}

int cl_mb_setup_link(ClWorld* w, int mb, int link, int joint_kind, double mass, const double* inertia3,
                     int parent, const double* rot_parent_to_this4, const double* axis3,
                     const double* parent_com_to_pivot3, const double* pivot_to_com3) {
  CHECK_WORLD
  if (!w->joint_ok(mb, link)) return CL_ERR_BAD_HANDLE;
  MultiBodyEntry& e = w->multibodies[mb];
  if (e.finalized) return CL_ERR_STATE;
  // parents come before children, so the links form a tree
  if (parent < -1 || parent >= link) return CL_ERR_BAD_ARGUMENT;
  if (!is_fin(mass) || mass <= 0 || !finite_n(inertia3, 3) || !finite_n(rot_parent_to_this4, 4) ||
      !finite_n(axis3, 3) || !finite_n(parent_com_to_pivot3, 3) || !finite_n(pivot_to_com3, 3))
    return CL_ERR_BAD_ARGUMENT;
  if (!(inertia3[0] > 0 && inertia3[1] > 0 && inertia3[2] > 0)) return CL_ERR_BAD_ARGUMENT;
  btQuaternion rot(rot_parent_to_this4[0], rot_parent_to_this4[1], rot_parent_to_this4[2], rot_parent_to_this4[3]);
  if (rot.length2() < 1e-12) return CL_ERR_BAD_ARGUMENT;
  rot.normalize();
  btVector3 axis(axis3[0], axis3[1], axis3[2]);
  btVector3 inertia(inertia3[0], inertia3[1], inertia3[2]);
  btVector3 pc(parent_com_to_pivot3[0], parent_com_to_pivot3[1], parent_com_to_pivot3[2]);
  btVector3 tc(pivot_to_com3[0], pivot_to_com3[1], pivot_to_com3[2]);
  GUARD_BEGIN
  switch (joint_kind) {
    case CL_JOINT_FIXED:
      e.mb->setupFixed(link, mass, inertia, parent, rot, pc, tc);
      break;
    case CL_JOINT_REVOLUTE:
    case CL_JOINT_PRISMATIC: {
      if (axis.length2() < 1e-12) return CL_ERR_BAD_ARGUMENT;
      axis.normalize();
      if (joint_kind == CL_JOINT_REVOLUTE)
        e.mb->setupRevolute(link, mass, inertia, parent, rot, axis, pc, tc, true);
      else
        e.mb->setupPrismatic(link, mass, inertia, parent, rot, axis, pc, tc, true);
      break;
    }
    default:
      return CL_ERR_BAD_ARGUMENT;
  }
  return CL_OK;
  GUARD_END
}

int cl_mb_add_collider(ClWorld* w, int mb, int link, int shape) {
  CHECK_WORLD
  if (!w->link_ok(mb, link) || !w->shape_ok(shape)) return CL_ERR_BAD_HANDLE;
  MultiBodyEntry& e = w->multibodies[mb];
  if (e.finalized || e.colliders[link + 1] || w->shape_is_plane[shape]) return CL_ERR_STATE;
  GUARD_BEGIN
  btMultiBodyLinkCollider* col = new btMultiBodyLinkCollider(e.mb, link);
  col->setCollisionShape(w->shapes[shape]);
  int id = (int)w->objects.size();
  col->setUserIndex(id);
  col->setUserIndex2(OBJ_LINK);
  w->objects.push_back(col);
  w->rigid_of_object.push_back(nullptr);
  e.colliders[link + 1] = col;
  if (link < 0) e.mb->setBaseCollider(col);
  else e.mb->getLink(link).m_collider = col;
  return id;
  GUARD_END
}

static void refresh_kinematics(btMultiBody* mb) {
  btAlignedObjectArray<btQuaternion> q;
  btAlignedObjectArray<btVector3> p;
  mb->forwardKinematics(q, p);
  mb->updateCollisionObjectWorldTransforms(q, p);
}

int cl_mb_finalize(ClWorld* w, int mb) {
  CHECK_WORLD
  if (!w->mb_ok(mb)) return CL_ERR_BAD_HANDLE;
  MultiBodyEntry& e = w->multibodies[mb];
  if (e.finalized) return CL_ERR_STATE;
  GUARD_BEGIN
  e.mb->finalizeMultiDof();
  w->world->addMultiBody(e.mb);
  for (size_t i = 0; i < e.colliders.size(); ++i) {
    btMultiBodyLinkCollider* col = e.colliders[i];
    int link = (int)i - 1;
    if (!col) {
      // Bullet dispatches a link's motors and limits by the island of the link's
      // collider; a link without one would have its motors silently skipped. Give
      // it a placeholder collider that collides with nothing.
      if (!w->placeholder) {
        w->placeholder = new btSphereShape(0.001);
        w->add_shape(w->placeholder);
      }
      col = new btMultiBodyLinkCollider(e.mb, link);
      col->setCollisionShape(w->placeholder);
      col->setUserIndex(-1);
      w->objects.push_back(col);
      w->rigid_of_object.push_back(nullptr);
      e.colliders[i] = col;
      if (link < 0) e.mb->setBaseCollider(col);
      else e.mb->getLink(link).m_collider = col;
      w->world->addCollisionObject(col, 0, 0);
      continue;
    }
    bool is_static = (i == 0) && e.mb->hasFixedBase();
    int group = is_static ? btBroadphaseProxy::StaticFilter : btBroadphaseProxy::DefaultFilter;
    int mask = is_static ? btBroadphaseProxy::AllFilter ^ btBroadphaseProxy::StaticFilter : btBroadphaseProxy::AllFilter;
    w->world->addCollisionObject(col, group, mask);
  }
  refresh_kinematics(e.mb);
  e.finalized = true;
  return CL_OK;
  GUARD_END
}

int cl_mb_set_joint_position(ClWorld* w, int mb, int link, double q) {
  CHECK_WORLD
  if (!w->joint_ok(mb, link)) return CL_ERR_BAD_HANDLE;
  if (!is_fin(q)) return CL_ERR_BAD_ARGUMENT;
  MultiBodyEntry& e = w->multibodies[mb];
  if (e.mb->getLink(link).m_jointType == btMultibodyLink::eFixed) return CL_ERR_BAD_ARGUMENT;
  e.mb->setJointPos(link, q);
  e.mb->setJointVel(link, 0.0);
  if (e.finalized) refresh_kinematics(e.mb);
  return CL_OK;
}

int cl_mb_joint_state(ClWorld* w, int mb, int link, double* q, double* qd) {
  CHECK_WORLD
  if (!w->joint_ok(mb, link)) return CL_ERR_BAD_HANDLE;
  if (!q || !qd) return CL_ERR_BAD_ARGUMENT;
  MultiBodyEntry& e = w->multibodies[mb];
  if (e.mb->getLink(link).m_jointType == btMultibodyLink::eFixed) { *q = 0; *qd = 0; return CL_OK; }
  *q = e.mb->getJointPos(link);
  *qd = e.mb->getJointVel(link);
  return CL_OK;
}

int cl_mb_link_pose(ClWorld* w, int mb, int link, double* pose7) {
  CHECK_WORLD
  if (!w->link_ok(mb, link)) return CL_ERR_BAD_HANDLE;
  if (!pose7) return CL_ERR_BAD_ARGUMENT;
  MultiBodyEntry& e = w->multibodies[mb];
  if (!e.finalized) return CL_ERR_STATE;
  btTransform t;
  if (link < 0) {
    t = e.mb->getBaseWorldTransform();
  } else {
    // position of the link's COM frame in world, from the multibody's own state
    btVector3 p = e.mb->localPosToWorld(link, btVector3(0, 0, 0));
    btMatrix3x3 r = e.mb->localFrameToWorld(link, btMatrix3x3::getIdentity());
    t = btTransform(r, p);
  }
  from_transform(t, pose7);
  return CL_OK;
}

int cl_mb_set_damping(ClWorld* w, int mb, double linear, double angular) {
  CHECK_WORLD
  if (!w->mb_ok(mb)) return CL_ERR_BAD_HANDLE;
  if (!(linear >= 0) || !(angular >= 0) || !is_fin(linear) || !is_fin(angular)) return CL_ERR_BAD_ARGUMENT;
  w->multibodies[mb].mb->setLinearDamping(linear);
  w->multibodies[mb].mb->setAngularDamping(angular);
  return CL_OK;
}

int cl_mb_add_motor(ClWorld* w, int mb, int link, double max_impulse) {
  CHECK_WORLD
  if (!w->joint_ok(mb, link)) return CL_ERR_BAD_HANDLE;
  if (!is_fin(max_impulse) || max_impulse < 0) return CL_ERR_BAD_ARGUMENT;
  MultiBodyEntry& e = w->multibodies[mb];
  if (!e.finalized) return CL_ERR_STATE;
  int type = e.mb->getLink(link).m_jointType;
  if (type != btMultibodyLink::eRevolute && type != btMultibodyLink::ePrismatic) return CL_ERR_BAD_ARGUMENT;
  GUARD_BEGIN
  btMultiBodyJointMotor* m = new btMultiBodyJointMotor(e.mb, link, 0, 0.0, max_impulse);
  // allocate the Jacobian and impulse storage now (Bullet would do it lazily in
  // the first solve), so getAppliedImpulse is valid before the first step
  m->finalizeMultiDof();
  w->constraints.push_back(m);
  w->world->addMultiBodyConstraint(m);
  MotorEntry me;
  me.motor = m;
  w->motors.push_back(me);
  return (int)w->motors.size() - 1;
  GUARD_END
}

int cl_motor_set(ClWorld* w, int motor, double position, double kp, double velocity, double kd,
                 double max_impulse) {
  CHECK_WORLD
  if (!w->motor_ok(motor)) return CL_ERR_BAD_HANDLE;
  if (!is_fin(position) || !is_fin(kp) || kp < 0 || !is_fin(velocity) || !is_fin(kd) || kd < 0 ||
      !is_fin(max_impulse) || max_impulse < 0)
    return CL_ERR_BAD_ARGUMENT;
  btMultiBodyJointMotor* m = w->motors[motor].motor;
  m->setPositionTarget(position, kp);
  m->setVelocityTarget(velocity, kd);
  m->setMaxAppliedImpulse(max_impulse);
  return CL_OK;
}

int cl_motor_applied_impulse(ClWorld* w, int motor, double* impulse) {
  CHECK_WORLD
  if (!w->motor_ok(motor)) return CL_ERR_BAD_HANDLE;
  if (!impulse) return CL_ERR_BAD_ARGUMENT;
  *impulse = w->motors[motor].motor->getAppliedImpulse(0);
  return CL_OK;
}

int cl_mb_add_joint_limit(ClWorld* w, int mb, int link, double lower, double upper) {
  CHECK_WORLD
  if (!w->joint_ok(mb, link)) return CL_ERR_BAD_HANDLE;
  if (!is_fin(lower) || !is_fin(upper) || lower > upper) return CL_ERR_BAD_ARGUMENT;
  MultiBodyEntry& e = w->multibodies[mb];
  if (!e.finalized) return CL_ERR_STATE;
  int type = e.mb->getLink(link).m_jointType;
  if (type != btMultibodyLink::eRevolute && type != btMultibodyLink::ePrismatic) return CL_ERR_BAD_ARGUMENT;
  GUARD_BEGIN
  btMultiBodyJointLimitConstraint* c = new btMultiBodyJointLimitConstraint(e.mb, link, lower, upper);
  c->finalizeMultiDof();
  w->constraints.push_back(c);
  w->world->addMultiBodyConstraint(c);
  return CL_OK;
  GUARD_END
}

int cl_object_set_friction(ClWorld* w, int object, double friction) {
  CHECK_WORLD
  if (!w->object_ok(object)) return CL_ERR_BAD_HANDLE;
  if (!is_fin(friction) || friction < 0) return CL_ERR_BAD_ARGUMENT;
  w->objects[object]->setFriction(friction);
  return CL_OK;
}

int cl_object_set_spinning_friction(ClWorld* w, int object, double torsion_length) {
  CHECK_WORLD
  if (!w->object_ok(object)) return CL_ERR_BAD_HANDLE;
  if (!is_fin(torsion_length) || torsion_length < 0) return CL_ERR_BAD_ARGUMENT;
  w->objects[object]->setSpinningFriction(torsion_length);
  return CL_OK;
}

int cl_contacts(ClWorld* w, int a, int b, double* out, int max_points) {
  CHECK_WORLD
  if (!w->object_ok(a) || !w->object_ok(b)) return CL_ERR_BAD_HANDLE;
  if (max_points < 0 || (max_points > 0 && !out)) return CL_ERR_BAD_ARGUMENT;
  const btCollisionObject* oa = w->objects[a];
  const btCollisionObject* ob = w->objects[b];
  int found = 0;
  int n_manifolds = w->dispatcher->getNumManifolds();
  for (int m = 0; m < n_manifolds; ++m) {
    const btPersistentManifold* man = w->dispatcher->getManifoldByIndexInternal(m);
    bool forward = man->getBody0() == oa && man->getBody1() == ob;
    bool reverse = man->getBody0() == ob && man->getBody1() == oa;
    if (!forward && !reverse) continue;
    for (int i = 0; i < man->getNumContacts(); ++i) {
      const btManifoldPoint& pt = man->getContactPoint(i);
      if (found < max_points) {
        double* o = out + CL_CONTACT_STRIDE * found;
        // Bullet: normal on body1 points from body1 toward body0.
        btVector3 pa = forward ? pt.getPositionWorldOnA() : pt.getPositionWorldOnB();
        btVector3 pb = forward ? pt.getPositionWorldOnB() : pt.getPositionWorldOnA();
        btVector3 n = forward ? pt.m_normalWorldOnB : -pt.m_normalWorldOnB;
        for (int k = 0; k < 3; ++k) { o[k] = pa[k]; o[3 + k] = pb[k]; o[6 + k] = n[k]; }
        o[9] = pt.getAppliedImpulse();
        o[10] = pt.getDistance();
      }
      ++found;
    }
  }
  return found;
}

}  // extern "C"
