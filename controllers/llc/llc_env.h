#pragma once
// An env acting through an LLC (env option `llc`): the action is the next H target
// states, each entry in [-1, 1] meaning mean + a sd of the LLC's data (B2's
// normalization); every step the LLC turns them into the inner env's action. Reward,
// observation and episode end are the inner env's, so train, rollout, grid and plot
// work on it unchanged.
#include <memory>

#include "controllers/learning/env.h"
#include "controllers/learning/locomotion_env.h"
#include "controllers/llc/llc.h"

namespace sparring {

class LlcEnv : public Env {
 public:
  // Throws std::invalid_argument when the LLC was trained on another env, at another
  // control rate or with another observation layout.
  LlcEnv(std::unique_ptr<LocomotionEnv> inner, Llc llc, const std::string& llcFile);
  const EnvSpec& spec() const override { return spec_; }
  void reset(uint64_t seed, Eigen::Ref<Eigen::VectorXd> observation) override;
  StepResult step(const Eigen::Ref<const Eigen::VectorXd>& action, Eigen::Ref<Eigen::VectorXd> observation) override;
  std::vector<std::string> stateNames() const override { return inner_->stateNames(); }
  std::vector<double> state() const override { return inner_->state(); }
  void setTrainingIteration(long iteration) override { inner_->setTrainingIteration(iteration); }
  const World* world() const override { return inner_->world(); }
  bool push(const Eigen::Vector3d& force) override { return inner_->push(force); }
  bool snapshot(EnvSnapshot& out) const override { return inner_->snapshot(out); }
  void restore(const EnvSnapshot& snapshot) override;
  const Llc& llc() const { return llc_; }

 private:
  std::unique_ptr<LocomotionEnv> inner_;
  Llc llc_;
  EnvSpec spec_;
  Eigen::VectorXd obs_, innerAction_;
  Eigen::MatrixXd targets_;
};

}  // namespace sparring
