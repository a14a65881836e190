#pragma once
// The ODE counterparts of the classic locomotion benchmarks (hopper, walker2d,
// halfcheetah), described by an env file (assets/envs/NAME.json, "sparring-env" v1):
// the scene, the control rate (frame_skip physics steps per env step), the episode
// length, the reward weights, the healthy ranges that end an episode, and the reset
// noise.
//
// Action: one value in [-1, 1] per DOF, the P-controller's target angle (the engine's
// actuation; the seed papers found target angles a better action space than torques):
// 0 is the ready pose, +-1 the joint's limits, linear in between on each side. With
// torqueActions (for the landscape tool's contrast) the value times the DOF's
// max_torque is applied as a joint torque instead.
// Reward per step: forward * (root x velocity over the step) + alive (while healthy)
//                  - control * |action|^2.
// Terminated when the root leaves the healthy height range or its pitch (planar) /
// tilt (3D) exceeds the limit, or the state stops being finite; truncated at max_steps.
// Observation: root height, root pitch (planar) or orientation quaternion (3D), joint
// angles, root linear and angular velocity (in-plane components for planar roots),
// joint rates; velocities clipped to +-10 as Gymnasium's MuJoCo envs do.
// Reset: the rest pose, with uniform noise on every body's velocities and on the
// initial targets, drawn from the episode's seed.
#include <memory>

#include "controllers/learning/env.h"
#include "engine/pose.h"
#include "engine/world.h"

namespace sparring {

// The LLC paper's tasks (its section B4), in place of
// the env's own reward: track a target state, the rest pose's observation with a root
// x velocity of 1 (walk), 4 (run), -1 (walkbwd) or 0 (balance, no velocity weight), or
// stand up from lying (standup: root height and rotation weighted 50, no velocity).
//   cost = sum (w (o - target))^2 / sum w^2,  r = -cost - 0.01 mean(a^2)
//   reward = max(0, (B + r) / B * dt) with B = bonus_per_observation * observations,
//   ending when the root is 0.2 m below its rest height; standup: reward r, no end
//   but the time limit, starting on the ground (the env file's standup pose).
enum class LocomotionTask { Default, Walk, Run, WalkBackward, Balance, StandUp };
LocomotionTask parseLocomotionTask(const std::string& name);  // "", default, walk, run, walkbwd, balance, standup

struct LocomotionSpec {
  std::string name, sceneFile;
  int frameSkip = 2;
  int maxSteps = 1000;
  double forwardWeight = 1, aliveBonus = 1, controlWeight = 1e-3;
  double minHeight = -1e9, maxHeight = 1e9;  // of the root bone's centre
  double maxPitch = 1e9;                      // radians
  double resetNoise = 0.005;
  bool torqueActions = false;  // analysis: actions are joint torques (a * max_torque) instead of target angles
  LocomotionTask task = LocomotionTask::Default;
  // "tasks" block: B's factor k per observation entry; the standup start, the root
  // turned about y by this many degrees (2D and 3D alike) and moved up by this much.
  double taskBonusPerObservation = 5;
  double standupPitchDeg = -90, standupLift = -0.8;
};

LocomotionSpec loadLocomotionSpec(const std::string& path);  // throws AssetError

class LocomotionEnv : public Env {
 public:
  explicit LocomotionEnv(const LocomotionSpec& spec);
  const EnvSpec& spec() const override { return spec_; }
  void reset(uint64_t seed, Eigen::Ref<Eigen::VectorXd> observation) override;
  StepResult step(const Eigen::Ref<const Eigen::VectorXd>& action, Eigen::Ref<Eigen::VectorXd> observation) override;
  std::vector<std::string> stateNames() const override;
  std::vector<double> state() const override;
  const World* world() const override { return world_.get(); }
  bool push(const Eigen::Vector3d& force) override;  // on the root bone, during the next step's first physics step
  bool snapshot(EnvSnapshot& out) const override;
  void restore(const EnvSnapshot& snapshot) override;

  // Exploration (controllers/llc): an episode that starts in the given pose (the
  // targets at its joint angles) and its observation; the noise-free reset pose; whether
  // the character touches the ground; the observation's entries by name.
  void resetToPose(const CharacterPose& pose, Eigen::Ref<Eigen::VectorXd> observation);
  // The state an observation describes (the root over the rest pose's x, y; velocities
  // past the observation's +-10 clip are lost): LLC training restarts from data.
  CharacterPose poseFromObservation(const Eigen::Ref<const Eigen::VectorXd>& observation) const;
  const CharacterPose& restPose() const { return restPose_; }
  bool touchesGround() const { return world_->touchesGround(0); }
  bool planar() const { return planar_; }
  std::vector<std::string> observationNames() const;
  void observe(Eigen::Ref<Eigen::VectorXd> o) const;  // the current state's observation

 private:
  double pitch() const;  // planar: signed turn about y; 3D: tilt of the root's up axis
  bool healthy() const;

  double taskReward(const Eigen::Ref<const Eigen::VectorXd>& o, double control, bool& terminated) const;

  LocomotionSpec loco_;
  EnvSpec spec_;
  Eigen::VectorXd taskTarget_, taskWeights_;  // tasks: the target observation and its weights
  CharacterPose taskStart_;                   // standup: the lying start
  double restHeight_ = 0;
  std::unique_ptr<World> world_;
  WorldState rest_;
  CharacterPose restPose_;
  bool planar_ = false;
  int dofs_ = 0, root_ = 0, steps_ = 0;
  std::vector<double> lo_, hi_, ready_, targets_, maxTorque_, torques_;
  mutable std::vector<double> angles_, rates_;  // observation scratch
  Eigen::Matrix3d restRotation_;
  Eigen::Vector3d queuedPush_{0, 0, 0};
};

}  // namespace sparring
