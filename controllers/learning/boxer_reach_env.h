#pragma once
// The boxer's reach task as an RL env (`boxer-reach`): red, in the ring opposite a
// passive blue, moves one hand to a point drawn as `sparring-bench reach` draws it;
// the MPC reaches within 5 cm in under 1 s (30 control ticks).
//
// Action: one value in [-1, 1] per DOF of red, its target angle (0 the ready pose,
// +-1 the joint's limits, as the locomotion envs map it). A step is one control tick
// (1/30 s: the match's rate).
// Observation (world frame; red stands at the origin facing +x): red's joint angles and
// rates, the reaching hand's position and velocity, the target, the hand-to-target
// vector, and which hand reaches (one-hot, left first).
// Reward per step: -(distance from the hand to the target, m) - 1e-3 |action|^2.
// Terminated when the hand is within 5 cm (the benchmark's success); truncated after
// 30 steps (max_steps). Reset: the settled ready stance (both boxers holding their ready targets for
// 15 ticks); the episode's seed draws the hand (even: left) and the target.
#include <memory>

#include "controllers/learning/env.h"
#include "engine/world.h"

namespace sparring {

class BoxerReachEnv : public Env {
 public:
  // maxSteps: the time limit (0: 30 steps, the benchmark's second). Throws AssetError.
  explicit BoxerReachEnv(const std::string& sceneFile, int maxSteps = 0);
  const EnvSpec& spec() const override { return spec_; }
  void reset(uint64_t seed, Eigen::Ref<Eigen::VectorXd> observation) override;
  StepResult step(const Eigen::Ref<const Eigen::VectorXd>& action, Eigen::Ref<Eigen::VectorXd> observation) override;
  std::vector<std::string> stateNames() const override;
  std::vector<double> state() const override;
  const World* world() const override { return world_.get(); }

 private:
  void observe(Eigen::Ref<Eigen::VectorXd> o) const;
  Eigen::Vector3d hand() const { return world_->effectorPosition(0, effectors_[hand_]); }

  EnvSpec spec_;
  std::unique_ptr<World> world_;
  WorldState settled_;
  int dofs_ = 0, stepsPerTick_ = 2, steps_ = 0, hand_ = 0;
  int effectors_[2] = {0, 0};
  std::vector<double> lo_, hi_, ready_, targets_;
  mutable std::vector<double> angles_, rates_;
  Eigen::Vector3d target_{0, 0, 0};
};

}  // namespace sparring
