#include "engine/world.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "engine/joint_angles.h"
#include "engine/ode_runtime.h"

namespace sparring {

namespace {

Eigen::Matrix3d toEigen(const dReal* R) {
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = R[r * 4 + c];
  return m;
}

Eigen::Vector3d toEigen3(const dReal* v) { return {v[0], v[1], v[2]}; }

void setOdeRotation(dBodyID body, const Eigen::Quaterniond& q) {
  dQuaternion dq = {q.w(), q.x(), q.y(), q.z()};
  dBodySetQuaternion(body, dq);
}

int param(int base, int axis) { return base + dParamGroup * axis; }

// Joint stops correct most of a violation within a step, so fast swings cannot
// carry a joint far past its limit.
constexpr double kStopErp = 0.8;

}  // namespace

World::World(SceneDef def) : def_(std::move(def)) {
  ensureOdeReady();
  build();
}

World::~World() {
  if (world_) dWorldSetStepThreadingImplementation(world_, nullptr, nullptr);
  if (threading_) dThreadingFreeImplementation(threading_);
  if (contactGroup_) dJointGroupDestroy(contactGroup_);
  if (space_) dSpaceDestroy(space_);  // destroys its geoms (cleanup mode on)
  if (world_) dWorldDestroy(world_);  // destroys bodies and joints
}

void World::build() {
  world_ = dWorldCreate();
  // Without its own threading implementation a world uses ODE's process-wide
  // default one, which concurrent worlds corrupt. Each world steps on its caller.
  threading_ = dThreadingAllocateSelfThreadedImplementation();
  dWorldSetStepThreadingImplementation(world_, dThreadingImplementationGetFunctions(threading_), threading_);
  space_ = dSimpleSpaceCreate(nullptr);  // fixed pair order: deterministic, and cheap at ~20 geoms
  contactGroup_ = dJointGroupCreate(0);
  dWorldSetGravity(world_, def_.gravity.x(), def_.gravity.y(), def_.gravity.z());
  dWorldSetERP(world_, def_.solver.erp);
  dWorldSetCFM(world_, def_.solver.cfm);
  dWorldSetQuickStepW(world_, def_.solver.sor);
  setSolverIterations(def_.solver.iterations);
  dWorldSetAutoDisableFlag(world_, 0);
  dWorldSetContactSurfaceLayer(world_, 0.001);
  if (def_.ground) {
    groundGeom_ = dCreatePlane(space_, 0, 0, 1, 0);
    dGeomSetData(groundGeom_, nullptr);
  }
  for (int c = 0; c < static_cast<int>(def_.characters.size()); ++c) buildCharacter(c);
  // Joint feedback for jointTorque(); sized once, so the pointers ODE keeps stay valid.
  motorFeedback_.assign(joints_.size(), dJointFeedback{});
  for (size_t i = 0; i < joints_.size(); ++i) {
    const RuntimeJoint& j = joints_[i];
    if (j.type == JointType::Ball) dJointSetFeedback(j.motor, &motorFeedback_[i]);
    else if (j.type != JointType::Fixed) dJointSetFeedback(j.joint, &motorFeedback_[i]);
  }
  feedback_.resize(kMaxContacts);
  contacts_.reserve(kMaxContacts);
}

void World::buildCharacter(int c) {
  const CharacterPlacement& place = def_.characters[c];
  const CharacterDef& cd = place.def;
  const Eigen::Quaterniond yaw(Eigen::AngleAxisd(place.yaw, Eigen::Vector3d::UnitZ()));
  auto toWorld = [&](const Eigen::Vector3d& p) -> Eigen::Vector3d { return place.position + yaw * p; };

  RuntimeCharacter rc;
  rc.firstBody = static_cast<int>(bodies_.size());
  rc.boneCount = static_cast<int>(cd.bones.size());
  rc.firstDof = static_cast<int>(targets_.size());
  rc.firstJoint = static_cast<int>(joints_.size());

  for (int b = 0; b < rc.boneCount; ++b) {
    const BoneDef& bone = cd.bones[b];
    dBodyID body = dBodyCreate(world_);
    dMass mass;
    dGeomID geom = nullptr;
    switch (bone.shape.type) {
      case ShapeType::Capsule:
        dMassSetCapsuleTotal(&mass, bone.mass, 3, bone.shape.radius, bone.shape.length);
        geom = dCreateCapsule(space_, bone.shape.radius, bone.shape.length);
        break;
      case ShapeType::Sphere:
        dMassSetSphereTotal(&mass, bone.mass, bone.shape.radius);
        geom = dCreateSphere(space_, bone.shape.radius);
        break;
      case ShapeType::Box:
        dMassSetBoxTotal(&mass, bone.mass, bone.shape.size.x(), bone.shape.size.y(), bone.shape.size.z());
        geom = dCreateBox(space_, bone.shape.size.x(), bone.shape.size.y(), bone.shape.size.z());
        break;
    }
    dBodySetMass(body, &mass);
    Eigen::Vector3d p = toWorld(bone.position);
    dBodySetPosition(body, p.x(), p.y(), p.z());
    setOdeRotation(body, yaw * bone.rotation);
    dGeomSetBody(geom, body);
    const int index = static_cast<int>(bodies_.size());
    // Geom data encodes the body index + 1 (0 is the ground).
    dGeomSetData(geom, reinterpret_cast<void*>(static_cast<intptr_t>(index + 1)));
    if (b == cd.rootBone && cd.rootAnchored) dBodySetKinematic(body);
    bodies_.push_back(body);
    geoms_.push_back(geom);
    bodyCharacter_.push_back(c);
  }

  int nextDof = rc.firstDof;
  for (const JointDef& jd : cd.joints) {
    RuntimeJoint rj;
    rj.type = jd.type;
    rj.parentBody = rc.firstBody + jd.parent;
    rj.childBody = rc.firstBody + jd.child;
    rj.firstDof = nextDof;
    rj.dofCount = dofCountOf(jd.type);
    nextDof += rj.dofCount;
    rj.gain = jd.gain;
    rj.maxSpeed = jd.maxSpeed;
    dBodyID parent = bodies_[rj.parentBody], child = bodies_[rj.childBody];
    const Eigen::Vector3d anchor = toWorld(jd.anchor);
    std::vector<Eigen::Vector3d> axes;
    for (const auto& a : jd.axes) axes.push_back(yaw * a);

    switch (jd.type) {
      case JointType::Fixed:
        rj.joint = dJointCreateFixed(world_, nullptr);
        dJointAttach(rj.joint, parent, child);
        dJointSetFixed(rj.joint);
        break;
      case JointType::Hinge:
        rj.joint = dJointCreateHinge(world_, nullptr);
        // ODE measures hinge angles of body1 relative to body2: child first.
        dJointAttach(rj.joint, child, parent);
        dJointSetHingeAnchor(rj.joint, anchor.x(), anchor.y(), anchor.z());
        dJointSetHingeAxis(rj.joint, axes[0].x(), axes[0].y(), axes[0].z());
        dJointSetHingeParam(rj.joint, dParamLoStop, jd.dofs[0].lo);
        dJointSetHingeParam(rj.joint, dParamHiStop, jd.dofs[0].hi);
        dJointSetHingeParam(rj.joint, dParamFMax, jd.dofs[0].maxTorque);
        dJointSetHingeParam(rj.joint, dParamStopERP, kStopErp);
        break;
      case JointType::Universal:
        // Child first (angles of the child relative to the parent); ODE's axis 1 is
        // fixed in body1 = child, so our parent-fixed axes[0] is ODE's axis 2.
        rj.joint = dJointCreateUniversal(world_, nullptr);
        dJointAttach(rj.joint, child, parent);
        dJointSetUniversalAnchor(rj.joint, anchor.x(), anchor.y(), anchor.z());
        dJointSetUniversalAxis1(rj.joint, axes[1].x(), axes[1].y(), axes[1].z());
        dJointSetUniversalAxis2(rj.joint, axes[0].x(), axes[0].y(), axes[0].z());
        for (int d = 0; d < 2; ++d) {
          const int odeAxis = 1 - d;
          dJointSetUniversalParam(rj.joint, param(dParamLoStop, odeAxis), jd.dofs[d].lo);
          dJointSetUniversalParam(rj.joint, param(dParamHiStop, odeAxis), jd.dofs[d].hi);
          dJointSetUniversalParam(rj.joint, param(dParamFMax, odeAxis), jd.dofs[d].maxTorque);
          dJointSetUniversalParam(rj.joint, param(dParamStopERP, odeAxis), kStopErp);
        }
        break;
      case JointType::Ball: {
        rj.joint = dJointCreateBall(world_, nullptr);
        dJointAttach(rj.joint, parent, child);
        dJointSetBallAnchor(rj.joint, anchor.x(), anchor.y(), anchor.z());
        // The AMotor carries motors and stops on the Euler axes; we supply its axes
        // and angles every step (user mode), computed by our own convention.
        rj.motor = dJointCreateAMotor(world_, nullptr);
        // ODE's AMotor drives body1 relative to body2: attach the child first so that
        // motor speeds and stops act on the child relative to the parent.
        dJointAttach(rj.motor, child, parent);
        dJointSetAMotorMode(rj.motor, dAMotorUser);
        dJointSetAMotorNumAxes(rj.motor, 3);
        const Eigen::Matrix3d P = toEigen(dBodyGetRotation(parent)), C = toEigen(dBodyGetRotation(child));
        Eigen::Matrix3d E;
        for (int i = 0; i < 3; ++i) E.col(i) = P.transpose() * axes[i];
        rj.frame = E;
        rj.restRelative = P.transpose() * C;
        for (int d = 0; d < 3; ++d) {
          dJointSetAMotorAxis(rj.motor, d, 0, axes[d].x(), axes[d].y(), axes[d].z());
          dJointSetAMotorParam(rj.motor, param(dParamLoStop, d), jd.dofs[d].lo);
          dJointSetAMotorParam(rj.motor, param(dParamHiStop, d), jd.dofs[d].hi);
          dJointSetAMotorParam(rj.motor, param(dParamFMax, d), jd.dofs[d].maxTorque);
          dJointSetAMotorParam(rj.motor, param(dParamStopERP, d), kStopErp);
        }
        break;
      }
    }
    for (const auto& dof : jd.dofs) {
      lo_.push_back(dof.lo);
      hi_.push_back(dof.hi);
      maxTorque_.push_back(dof.maxTorque);
      torques_.push_back(0);
    }
    joints_.push_back(rj);
    jointCharacter_.push_back(c);
  }
  rc.jointCount = static_cast<int>(joints_.size()) - rc.firstJoint;
  rc.dofCount = cd.dofCount();
  targets_.insert(targets_.end(), cd.readyPose.begin(), cd.readyPose.end());
  if (cd.rootPlanar) {
    PlanarRoot pr;
    pr.body = rc.firstBody + cd.rootBone;
    dBodyID root = bodies_[pr.body];
    pr.normal = yaw * Eigen::Vector3d::UnitY();
    pr.offset = pr.normal.dot(toEigen3(dBodyGetPosition(root)));
    pr.rest = toEigen(dBodyGetRotation(root));
    const Eigen::Vector3d forward = yaw * Eigen::Vector3d::UnitX();
    // No velocity across the plane, no turning about the in-plane axes (global frame).
    dJointID lmotor = dJointCreateLMotor(world_, nullptr);
    dJointAttach(lmotor, root, nullptr);
    dJointSetLMotorNumAxes(lmotor, 1);
    dJointSetLMotorAxis(lmotor, 0, 0, pr.normal.x(), pr.normal.y(), pr.normal.z());
    dJointSetLMotorParam(lmotor, dParamVel, 0);
    dJointSetLMotorParam(lmotor, dParamFMax, dInfinity);
    dJointID amotor = dJointCreateAMotor(world_, nullptr);
    dJointAttach(amotor, root, nullptr);
    dJointSetAMotorMode(amotor, dAMotorUser);
    dJointSetAMotorNumAxes(amotor, 2);
    dJointSetAMotorAxis(amotor, 0, 0, forward.x(), forward.y(), forward.z());
    dJointSetAMotorAxis(amotor, 1, 0, 0, 0, 1);
    for (int d = 0; d < 2; ++d) {
      dJointSetAMotorParam(amotor, param(dParamVel, d), 0);
      dJointSetAMotorParam(amotor, param(dParamFMax, d), dInfinity);
    }
    planarRoots_.push_back(pr);
  }
  characters_.push_back(rc);
}

void World::projectPlanarRoots() {
  for (const PlanarRoot& pr : planarRoots_) {
    dBodyID b = bodies_[pr.body];
    const Eigen::Vector3d& n = pr.normal;
    Eigen::Vector3d p = toEigen3(dBodyGetPosition(b)), v = toEigen3(dBodyGetLinearVel(b)), w = toEigen3(dBodyGetAngularVel(b));
    p -= n * (n.dot(p) - pr.offset);
    v -= n * n.dot(v);
    w = n * n.dot(w);
    // The rotation relative to rest, reduced to its turn about the normal.
    const Eigen::Matrix3d m = toEigen(dBodyGetRotation(b)) * pr.rest.transpose();
    const Eigen::Vector3d skew(m(2, 1) - m(1, 2), m(0, 2) - m(2, 0), m(1, 0) - m(0, 1));
    const double angle = std::atan2(0.5 * n.dot(skew), 0.5 * (m.trace() - 1 - (1 - n.dot(m * n))));
    const Eigen::Matrix3d r = Eigen::AngleAxisd(angle, n).toRotationMatrix() * pr.rest;
    dBodySetPosition(b, p.x(), p.y(), p.z());
    dBodySetLinearVel(b, v.x(), v.y(), v.z());
    dBodySetAngularVel(b, w.x(), w.y(), w.z());
    setOdeRotation(b, Eigen::Quaterniond(r));
  }
}

std::unique_ptr<World> World::clone() const {
  auto copy = std::make_unique<World>(def_);
  copy->setSolverIterations(solverIterations_);  // def_ holds the solver method
  copy->restore(capture());
  return copy;
}

void World::setSolverIterations(int iterations) {
  solverIterations_ = std::clamp(iterations, 1, 500);
  dWorldSetQuickStepNumIterations(world_, solverIterations_);
}

void World::setTargets(int c, std::span<const double> targets) {
  const RuntimeCharacter& rc = characters_[c];
  if (static_cast<int>(targets.size()) != rc.dofCount)
    throw std::invalid_argument("setTargets: expected " + std::to_string(rc.dofCount) + " targets, got " +
                                std::to_string(targets.size()));
  for (int d = 0; d < rc.dofCount; ++d) {
    const int i = rc.firstDof + d;
    targets_[i] = std::clamp(targets[d], lo_[i], hi_[i]);
  }
  if (characters_[c].torqueMode) {
    setMotorLimits(c, true);
    characters_[c].torqueMode = false;
  }
}

void World::setTorques(int c, std::span<const double> torques) {
  RuntimeCharacter& rc = characters_[c];
  if (static_cast<int>(torques.size()) != rc.dofCount)
    throw std::invalid_argument("setTorques: expected " + std::to_string(rc.dofCount) + " torques, got " +
                                std::to_string(torques.size()));
  for (int d = 0; d < rc.dofCount; ++d) {
    const int i = rc.firstDof + d;
    torques_[i] = std::isfinite(torques[d]) ? std::clamp(torques[d], -maxTorque_[i], maxTorque_[i]) : 0.0;
  }
  if (!rc.torqueMode) setMotorLimits(c, false);
  rc.torqueMode = true;
}

void World::setMotorLimits(int c, bool on) {
  const RuntimeCharacter& rc = characters_[c];
  for (int k = rc.firstJoint; k < rc.firstJoint + rc.jointCount; ++k) {
    const RuntimeJoint& j = joints_[k];
    for (int d = 0; d < j.dofCount; ++d) {
      const double fmax = on ? maxTorque_[j.firstDof + d] : 0.0;
      switch (j.type) {
        case JointType::Fixed: break;
        case JointType::Hinge: dJointSetHingeParam(j.joint, dParamFMax, fmax); break;
        case JointType::Universal: dJointSetUniversalParam(j.joint, param(dParamFMax, 1 - d), fmax); break;
        case JointType::Ball: dJointSetAMotorParam(j.motor, param(dParamFMax, d), fmax); break;
      }
    }
  }
}

std::span<const double> World::targets(int c) const {
  return {targets_.data() + characters_[c].firstDof, static_cast<size_t>(characters_[c].dofCount)};
}

void World::readJoint(const RuntimeJoint& j, double* angles, double* rates) const {
  switch (j.type) {
    case JointType::Fixed: break;
    case JointType::Hinge:
      angles[0] = dJointGetHingeAngle(j.joint);
      if (rates) rates[0] = dJointGetHingeAngleRate(j.joint);
      break;
    case JointType::Universal:
      angles[0] = dJointGetUniversalAngle2(j.joint);
      angles[1] = dJointGetUniversalAngle1(j.joint);
      if (rates) {
        rates[0] = dJointGetUniversalAngle2Rate(j.joint);
        rates[1] = dJointGetUniversalAngle1Rate(j.joint);
      }
      break;
    case JointType::Ball: {
      dBodyID p = bodies_[j.parentBody], c = bodies_[j.childBody];
      auto a = ballJointAngles(toEigen(dBodyGetRotation(p)), toEigen(dBodyGetRotation(c)), j.frame, j.restRelative);
      for (int d = 0; d < 3; ++d) angles[d] = a.angle[d];
      if (rates) {
        Eigen::Vector3d w = toEigen3(dBodyGetAngularVel(c)) - toEigen3(dBodyGetAngularVel(p));
        Eigen::Vector3d r = ballJointRates(a, w);
        for (int d = 0; d < 3; ++d) rates[d] = r[d];
      }
      break;
    }
  }
}

double World::motorSpeed(const RuntimeJoint& j, int dof, double angle) const {
  return std::clamp(j.gain * (targets_[j.firstDof + dof] - angle), -j.maxSpeed, j.maxSpeed);
}

// Torques on the child relative to the parent, along the same axes the motors use
// (both joints attach the child as body1, so a positive torque raises the angle).
void World::applyTorques(const RuntimeJoint& j) {
  const double* t = torques_.data() + j.firstDof;
  switch (j.type) {
    case JointType::Fixed: break;
    case JointType::Hinge: dJointAddHingeTorque(j.joint, t[0]); break;
    case JointType::Universal: dJointAddUniversalTorques(j.joint, t[1], t[0]); break;  // ODE axis 1 is our DOF 1
    case JointType::Ball: {
      dBodyID p = bodies_[j.parentBody], c = bodies_[j.childBody];
      auto a = ballJointAngles(toEigen(dBodyGetRotation(p)), toEigen(dBodyGetRotation(c)), j.frame, j.restRelative);
      for (int d = 0; d < 3; ++d) {
        dJointSetAMotorAxis(j.motor, d, 0, a.axis[d].x(), a.axis[d].y(), a.axis[d].z());
        dJointSetAMotorAngle(j.motor, d, a.angle[d]);  // for the stops
      }
      dJointAddAMotorTorques(j.motor, t[0], t[1], t[2]);
      break;
    }
  }
}

void World::applyMotors() {
  for (size_t k = 0; k < joints_.size(); ++k) {
    const RuntimeJoint& j = joints_[k];
    if (characters_[jointCharacter_[k]].torqueMode) {
      applyTorques(j);
      continue;
    }
    switch (j.type) {
      case JointType::Fixed: break;
      case JointType::Hinge:
        dJointSetHingeParam(j.joint, dParamVel, motorSpeed(j, 0, dJointGetHingeAngle(j.joint)));
        break;
      case JointType::Universal:
        dJointSetUniversalParam(j.joint, dParamVel2, motorSpeed(j, 0, dJointGetUniversalAngle2(j.joint)));
        dJointSetUniversalParam(j.joint, dParamVel, motorSpeed(j, 1, dJointGetUniversalAngle1(j.joint)));
        break;
      case JointType::Ball: {
        dBodyID p = bodies_[j.parentBody], c = bodies_[j.childBody];
        auto a = ballJointAngles(toEigen(dBodyGetRotation(p)), toEigen(dBodyGetRotation(c)), j.frame, j.restRelative);
        // The motors hold the relative angular velocity's projections on the (not
        // orthogonal) Euler axes; ask for v = G r, G their Gram matrix, so that the Euler
        // angle rates are exactly the P-controller's r.
        double r[3];
        for (int d = 0; d < 3; ++d) r[d] = motorSpeed(j, d, a.angle[d]);
        const double s = a.axis[0].dot(a.axis[2]);  // a1 is orthogonal to a0 and a2
        const double v[3] = {r[0] + s * r[2], r[1], r[2] + s * r[0]};
        for (int d = 0; d < 3; ++d) {
          dJointSetAMotorAxis(j.motor, d, 0, a.axis[d].x(), a.axis[d].y(), a.axis[d].z());
          dJointSetAMotorAngle(j.motor, d, a.angle[d]);  // for the stops
          dJointSetAMotorParam(j.motor, param(dParamVel, d), v[d]);
        }
        break;
      }
    }
  }
}

void World::step() {
  ensureOdeReady();
  applyMotors();
  contacts_.clear();
  droppedContacts_ = 0;
  collideAll();
  setSolverSeed(solverSeed_);
  if (def_.solver.method == SolverOptions::Method::Exact)
    dWorldStep(world_, def_.timestep);
  else
    dWorldQuickStep(world_, def_.timestep);
  projectPlanarRoots();
  solverSeed_ = solverSeed();
  finishContactReport();
  dJointGroupEmpty(contactGroup_);
  ++stepCount_;
}

Eigen::Vector3d World::jointTorque(int c, int joint) const {
  const int i = characters_[c].firstJoint + joint;
  const RuntimeJoint& j = joints_[i];
  // ODE reports what the joint applied on body1, which is the child for every motored joint.
  const Eigen::Vector3d t(motorFeedback_[i].t1[0], motorFeedback_[i].t1[1], motorFeedback_[i].t1[2]);
  switch (j.type) {
    case JointType::Fixed: return Eigen::Vector3d::Zero();
    case JointType::Ball: return t;  // the AMotor's rows only: motors and stops
    case JointType::Hinge: {
      dVector3 a;
      dJointGetHingeAxis(j.joint, a);
      const Eigen::Vector3d axis(a[0], a[1], a[2]);
      return axis * axis.dot(t);
    }
    case JointType::Universal: {
      dVector3 a1, a2;
      dJointGetUniversalAxis1(j.joint, a1);
      dJointGetUniversalAxis2(j.joint, a2);
      const Eigen::Vector3d u(a1[0], a1[1], a1[2]), v(a2[0], a2[1], a2[2]);
      return u * u.dot(t) + v * v.dot(t);
    }
  }
  return Eigen::Vector3d::Zero();
}

void World::jointAngles(int c, std::span<double> angles, std::span<double> rates) const {
  const RuntimeCharacter& rc = characters_[c];
  if (static_cast<int>(angles.size()) != rc.dofCount || (!rates.empty() && static_cast<int>(rates.size()) != rc.dofCount))
    throw std::invalid_argument("jointAngles: spans must hold one value per DOF");
  for (int i = 0; i < rc.jointCount; ++i) {
    const RuntimeJoint& j = joints_[rc.firstJoint + i];
    const int local = j.firstDof - rc.firstDof;
    readJoint(j, angles.data() + local, rates.empty() ? nullptr : rates.data() + local);
  }
}

Eigen::Vector3d World::bonePosition(int c, int bone) const { return toEigen3(dBodyGetPosition(odeBody(c, bone))); }
Eigen::Matrix3d World::boneRotation(int c, int bone) const { return toEigen(dBodyGetRotation(odeBody(c, bone))); }
Eigen::Vector3d World::boneLinearVelocity(int c, int bone) const {
  return toEigen3(dBodyGetLinearVel(odeBody(c, bone)));
}
Eigen::Vector3d World::boneAngularVelocity(int c, int bone) const {
  return toEigen3(dBodyGetAngularVel(odeBody(c, bone)));
}

Eigen::Vector3d World::effectorPosition(int c, int e) const {
  const EffectorDef& ed = character(c).effectors[e];
  dVector3 out;
  dBodyGetRelPointPos(odeBody(c, ed.bone), ed.offset.x(), ed.offset.y(), ed.offset.z(), out);
  return toEigen3(out);
}

Eigen::Vector3d World::effectorVelocity(int c, int e) const {
  const EffectorDef& ed = character(c).effectors[e];
  dVector3 out;
  dBodyGetRelPointVel(odeBody(c, ed.bone), ed.offset.x(), ed.offset.y(), ed.offset.z(), out);
  return toEigen3(out);
}

Eigen::Vector3d World::centerOfMass(int c) const {
  const CharacterDef& cd = character(c);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int b = 0; b < static_cast<int>(cd.bones.size()); ++b) sum += cd.bones[b].mass * bonePosition(c, b);
  return sum / cd.totalMass();
}

Eigen::Vector3d World::centerOfMassVelocity(int c) const {
  const CharacterDef& cd = character(c);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int b = 0; b < static_cast<int>(cd.bones.size()); ++b) sum += cd.bones[b].mass * boneLinearVelocity(c, b);
  return sum / cd.totalMass();
}

void World::capture(WorldState& out) const {
  out.stepCount = stepCount_;
  out.solverSeed = solverSeed_;
  out.bodies.resize(bodies_.size());
  for (size_t i = 0; i < bodies_.size(); ++i) {
    BodyState& s = out.bodies[i];
    std::copy_n(dBodyGetPosition(bodies_[i]), 3, s.position);
    std::copy_n(dBodyGetQuaternion(bodies_[i]), 4, s.quaternion);
    std::copy_n(dBodyGetRotation(bodies_[i]), 12, s.rotation);
    std::copy_n(dBodyGetLinearVel(bodies_[i]), 3, s.linearVelocity);
    std::copy_n(dBodyGetAngularVel(bodies_[i]), 3, s.angularVelocity);
  }
  out.targets = targets_;
}

WorldState World::capture() const {
  WorldState s;
  capture(s);
  return s;
}

void World::restore(const WorldState& s) {
  if (s.bodies.size() != bodies_.size() || s.targets.size() != targets_.size())
    throw std::invalid_argument("restore: the state belongs to a different scene (" + std::to_string(s.bodies.size()) +
                                " bodies, " + std::to_string(s.targets.size()) + " targets; this world has " +
                                std::to_string(bodies_.size()) + " and " + std::to_string(targets_.size()) + ")");
  for (size_t i = 0; i < bodies_.size(); ++i) {
    const BodyState& b = s.bodies[i];
    dBodyID body = bodies_[i];
    dBodySetPosition(body, b.position[0], b.position[1], b.position[2]);  // also marks the geoms moved
    // dBodySetQuaternion renormalises and dBodySetRotation converts, neither bit-exact:
    // write ODE's own storage (the getters return pointers to it) verbatim instead.
    std::copy_n(b.quaternion, 4, const_cast<dReal*>(dBodyGetQuaternion(body)));
    std::copy_n(b.rotation, 12, const_cast<dReal*>(dBodyGetRotation(body)));
    dBodySetLinearVel(body, b.linearVelocity[0], b.linearVelocity[1], b.linearVelocity[2]);
    dBodySetAngularVel(body, b.angularVelocity[0], b.angularVelocity[1], b.angularVelocity[2]);
    dBodySetForce(body, 0, 0, 0);
    dBodySetTorque(body, 0, 0, 0);
  }
  targets_ = s.targets;
  stepCount_ = s.stepCount;
  solverSeed_ = s.solverSeed;
  contacts_.clear();
}

}  // namespace sparring
