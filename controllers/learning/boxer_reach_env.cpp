#include "controllers/learning/boxer_reach_env.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "controllers/boxer_tasks.h"
#include "engine/asset_error.h"
#include "engine/scene_def.h"
#include "controllers/learning/target_actions.h"
#include "controllers/tick_clock.h"

namespace sparring {

namespace {
constexpr int kSettleTicks = 15;
constexpr double kControlWeight = 1e-3;
}  // namespace

BoxerReachEnv::BoxerReachEnv(const std::string& sceneFile, int maxSteps) {
  const SceneDef scene = loadScene(sceneFile);
  if (scene.characters.size() != 2) throw AssetError(sceneFile, "characters", "the boxing ring holds two boxers");
  world_ = std::make_unique<World>(scene);
  const CharacterDef& red = world_->character(0);
  for (int h = 0; h < 2; ++h) {
    const char* name = h == 0 ? "hand_l" : "hand_r";
    effectors_[h] = red.effectorIndex(name);
    if (effectors_[h] < 0) throw AssetError(sceneFile, "characters", std::string("red has no effector '") + name + "' to reach with");
  }
  dofs_ = world_->dofCount(0);
  for (const JointDef& j : red.joints)
    for (const DofDef& d : j.dofs) lo_.push_back(d.lo), hi_.push_back(d.hi);
  ready_ = red.readyPose.empty() ? std::vector<double>(dofs_, 0.0) : red.readyPose;
  for (int d = 0; d < dofs_; ++d) ready_[d] = std::clamp(ready_[d], lo_[d], hi_[d]);
  targets_ = ready_;
  angles_.assign(dofs_, 0.0);
  rates_.assign(dofs_, 0.0);
  stepsPerTick_ = physicsStepsPerTick(kDefaultTickHz, world_->timestep());  // the match's control rate
  // Both boxers settle into their ready stance, holding the targets they start with.
  for (int i = 0; i < kSettleTicks * stepsPerTick_; ++i) world_->step();
  settled_ = world_->capture();
  spec_.name = "boxer-reach";
  spec_.actions = dofs_;
  spec_.low = Eigen::VectorXd::Constant(dofs_, -1);
  spec_.high = Eigen::VectorXd::Constant(dofs_, 1);
  spec_.maxSteps = maxSteps > 0 ? maxSteps : kReachTicks;
  spec_.stepSeconds = stepsPerTick_ * world_->timestep();
  spec_.observations = 2 * dofs_ + 3 * 4 + 2;
}

void BoxerReachEnv::reset(uint64_t seed, Eigen::Ref<Eigen::VectorXd> observation) {
  world_->restore(settled_);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uniform(0, 1);
  hand_ = static_cast<int>(seed % 2);
  target_ = drawReachTarget(world_->character(0), hand_, [&] { return uniform(rng); });
  steps_ = 0;
  observe(observation);
}

StepResult BoxerReachEnv::step(const Eigen::Ref<const Eigen::VectorXd>& action, Eigen::Ref<Eigen::VectorXd> observation) {
  const double control = actionTargets(action, ready_, lo_, hi_, targets_);
  world_->setTargets(0, targets_);
  for (int s = 0; s < stepsPerTick_; ++s) world_->step();
  ++steps_;
  observe(observation);
  const double distance = (hand() - target_).norm();
  StepResult r;
  r.reward = -distance - kControlWeight * control;
  r.terminated = distance < kReachTolerance;
  r.truncated = !r.terminated && steps_ >= spec_.maxSteps;
  if (!observation.allFinite()) {  // a blown-up simulation ends the episode, never a NaN
    observation.setZero();
    r.reward = -10, r.terminated = true, r.truncated = false;
  }
  return r;
}

void BoxerReachEnv::observe(Eigen::Ref<Eigen::VectorXd> o) const {
  world_->jointAngles(0, angles_, rates_);
  int k = 0;
  for (int d = 0; d < dofs_; ++d) o[k++] = angles_[d];
  for (int d = 0; d < dofs_; ++d) o[k++] = std::clamp(rates_[d], -10.0, 10.0);
  const Eigen::Vector3d p = hand(), v = world_->effectorVelocity(0, effectors_[hand_]), to = target_ - p;
  for (const Eigen::Vector3d& x : {p, v, target_, to})
    for (int i = 0; i < 3; ++i) o[k++] = x[i];
  o[k++] = hand_ == 0, o[k++] = hand_ == 1;
}

std::vector<std::string> BoxerReachEnv::stateNames() const {
  std::vector<std::string> names{"hand", "hand_x", "hand_y", "hand_z", "target_x", "target_y", "target_z", "distance"};
  for (const auto& n : world_->character(0).dofNames()) names.push_back(n);
  return names;
}

std::vector<double> BoxerReachEnv::state() const {
  const Eigen::Vector3d p = hand();
  std::vector<double> s{double(hand_), p.x(), p.y(), p.z(), target_.x(), target_.y(), target_.z(), (p - target_).norm()};
  std::vector<double> a(dofs_);
  world_->jointAngles(0, a, {});
  s.insert(s.end(), a.begin(), a.end());
  return s;
}

}  // namespace sparring
