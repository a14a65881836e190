#pragma once
// A physics world built from a SceneDef: ODE bodies, geoms and joints for every
// character, P-controlled joint motors, contacts with a per-step report, and exact
// capture/restore. Time advances only through step(), by the scene's fixed step.
//
// A World is used by one thread at a time; clone() gives independent copies for
// worker threads (each with its own solver RNG state, see ode_runtime.h).
#include <ode/ode.h>

#include <Eigen/Core>
#include <array>
#include <memory>
#include <span>
#include <vector>

#include "engine/contact.h"
#include "engine/scene_def.h"
#include "engine/world_state.h"

namespace sparring {

class World {
 public:
  explicit World(SceneDef def);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  // A new world from the same definition, in this world's exact state.
  std::unique_ptr<World> clone() const;

  const SceneDef& def() const { return def_; }
  double timestep() const { return def_.timestep; }
  uint64_t stepCount() const { return stepCount_; }
  double time() const { return static_cast<double>(stepCount_) * def_.timestep; }
  int characterCount() const { return static_cast<int>(characters_.size()); }
  const CharacterDef& character(int c) const { return def_.characters[c].def; }
  int dofCount(int c) const { return characters_[c].dofCount; }
  int bodyCount() const { return static_cast<int>(bodies_.size()); }

  // Actuation: one target angle per DOF (radians), clamped to the joint limits. The
  // P-controller turns targets into motor speeds each step.
  void setTargets(int c, std::span<const double> targets);
  std::span<const double> targets(int c) const;
  // The alternative for analysis (the landscape tool's torque mode): joint torques
  // (N m, one per DOF, clamped to each DOF's max_torque) applied at every step instead
  // of the P-controller, whose motors are switched off until setTargets() is called
  // again. Torques are an input, not state: capture() does not hold them.
  void setTorques(int c, std::span<const double> torques);
  bool torqueMode(int c) const { return characters_[c].torqueMode; }

  void step();

  // Observation (world frame). Angles follow the convention in joint_angles.h.
  void jointAngles(int c, std::span<double> angles, std::span<double> rates) const;
  Eigen::Vector3d bonePosition(int c, int bone) const;
  Eigen::Matrix3d boneRotation(int c, int bone) const;
  Eigen::Vector3d boneLinearVelocity(int c, int bone) const;
  Eigen::Vector3d boneAngularVelocity(int c, int bone) const;
  Eigen::Vector3d effectorPosition(int c, int effector) const;
  Eigen::Vector3d effectorVelocity(int c, int effector) const;
  Eigen::Vector3d centerOfMass(int c) const;
  Eigen::Vector3d centerOfMassVelocity(int c) const;
  // The torque a joint's motors and stops applied on its child bone during the last
  // step (world frame, N m; a hinge's part along its axis). Zero for fixed joints.
  Eigen::Vector3d jointTorque(int c, int joint) const;

  // Contacts created during the last step, with the impulses the solver applied: the
  // first kMaxContacts of them. Every contact acts in the simulation; those past the
  // report's capacity are only counted.
  const std::vector<Contact>& contacts() const { return contacts_; }
  // Whether any bone of character c touches (or penetrates) the ground now: a collision
  // query that creates no contact and changes nothing (false without a ground).
  bool touchesGround(int c) const;
  int droppedContacts() const { return droppedContacts_; }  // simulated, not reported, last step

  void capture(WorldState& out) const;
  WorldState capture() const;
  void restore(const WorldState& s);  // throws std::invalid_argument on a mismatched state
  uint64_t stateHash() const { return hashState(capture()); }

  // Cheaper planning models may run fewer solver iterations than the match, or the
  // iterative solver where the match runs the exact one.
  void setSolverIterations(int iterations);
  int solverIterations() const { return solverIterations_; }
  void setSolverMethod(SolverOptions::Method method) { def_.solver.method = method; }
  SolverOptions::Method solverMethod() const { return def_.solver.method; }

  // Raw ODE handles, for renderers and the raw-ODE baseline benchmark.
  dWorldID odeWorld() const { return world_; }
  dSpaceID odeSpace() const { return space_; }
  dJointGroupID odeContactGroup() const { return contactGroup_; }
  dBodyID odeBody(int c, int bone) const { return bodies_[characters_[c].firstBody + bone]; }
  dGeomID odeGeom(int c, int bone) const { return geoms_[characters_[c].firstBody + bone]; }

  static constexpr int kMaxContacts = 512;

 private:
  struct RuntimeJoint {
    JointType type;
    dJointID joint = nullptr;
    dJointID motor = nullptr;  // ball joints: an AMotor in user mode
    int parentBody = -1, childBody = -1, firstDof = 0, dofCount = 0;
    double gain = 0, maxSpeed = 0;
    Eigen::Matrix3d frame;         // ball: joint frame E in the parent's local frame
    Eigen::Matrix3d restRelative;  // ball: parent^T child at rest
  };
  struct RuntimeCharacter {
    int firstBody = 0, boneCount = 0, firstDof = 0, dofCount = 0, firstJoint = 0, jointCount = 0;
    bool torqueMode = false;
  };
  // A planar root: motors hold its velocity in the plane; projectPlanarRoots() removes
  // the solver's residual drift after each step.
  struct PlanarRoot {
    int body = -1;
    Eigen::Vector3d normal{0, 1, 0};
    double offset = 0;                 // normal . position of the plane
    Eigen::Matrix3d rest;              // the root's rest rotation
  };
  void projectPlanarRoots();
  std::vector<PlanarRoot> planarRoots_;

  void build();
  void buildCharacter(int c);
  void applyMotors();
  void applyTorques(const RuntimeJoint& j);
  void setMotorLimits(int c, bool on);  // the P-controller's motor force limits, or zero
  double motorSpeed(const RuntimeJoint& j, int dof, double angle) const;
  void readJoint(const RuntimeJoint& j, double* angles, double* rates) const;
  void collideAll();  // every pair that may touch, in one fixed order
  void collide(dGeomID g1, dGeomID g2);
  void finishContactReport();

  SceneDef def_;
  dWorldID world_ = nullptr;
  dThreadingImplementationID threading_ = nullptr;
  dSpaceID space_ = nullptr;
  dJointGroupID contactGroup_ = nullptr;
  dGeomID groundGeom_ = nullptr;
  std::vector<RuntimeCharacter> characters_;
  std::vector<dBodyID> bodies_;
  std::vector<dGeomID> geoms_;
  std::vector<std::array<dReal, 6>> aabbs_;  // scratch of collideAll()
  std::vector<int> bodyCharacter_;   // body index -> character
  std::vector<RuntimeJoint> joints_;
  std::vector<double> targets_, lo_, hi_;
  std::vector<double> torques_, maxTorque_;  // per DOF, as targets_
  std::vector<int> jointCharacter_;          // joint index -> character
  std::vector<Contact> contacts_;
  std::vector<dJointFeedback> feedback_;
  std::vector<dJointFeedback> motorFeedback_;  // one per joint, for jointTorque()
  dContactGeom contactScratch_[16];
  int droppedContacts_ = 0;
  int solverIterations_ = 20;
  uint64_t stepCount_ = 0;
  uint32_t solverSeed_ = 0;
};

}  // namespace sparring
