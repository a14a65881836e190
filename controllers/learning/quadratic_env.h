#pragma once
// The PPO-CMA paper's didactic task: a stateless 2D quadratic. Each episode is one
// action a in [-10, 10]^2 with reward -|a - optimum|^2, optimum (5, 5); the
// observation is a constant 0. Used to see how an algorithm adapts its exploration
// variance (PPO-CMA widens it far from the optimum and narrows it close to it).
#include "controllers/learning/env.h"

namespace sparring {

class QuadraticEnv : public Env {
 public:
  QuadraticEnv();
  const EnvSpec& spec() const override { return spec_; }
  void reset(uint64_t seed, Eigen::Ref<Eigen::VectorXd> observation) override;
  StepResult step(const Eigen::Ref<const Eigen::VectorXd>& action, Eigen::Ref<Eigen::VectorXd> observation) override;
  std::vector<std::string> stateNames() const override { return {"last_x", "last_y"}; }
  std::vector<double> state() const override { return {last_[0], last_[1]}; }
  static Eigen::Vector2d optimum() { return {5, 5}; }

 private:
  EnvSpec spec_;
  Eigen::Vector2d last_{0, 0};
};

}  // namespace sparring
