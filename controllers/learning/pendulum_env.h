#pragma once
// Gymnasium's Pendulum-v1, constant for constant, so returns compare with published
// ones: g = 10, m = l = 1, dt = 0.05, torque in [-2, 2], speed clipped to 8, 200
// steps; reward = -(angle^2 + 0.1 speed^2 + 0.001 torque^2) of the state before the
// step; reset: angle ~ U[-pi, pi], speed ~ U[-1, 1]. Observation (cos, sin, speed).
// Analytic dynamics (no ODE), like the original.
#include "controllers/learning/env.h"

namespace sparring {

class PendulumEnv : public Env {
 public:
  PendulumEnv();
  const EnvSpec& spec() const override { return spec_; }
  void reset(uint64_t seed, Eigen::Ref<Eigen::VectorXd> observation) override;
  StepResult step(const Eigen::Ref<const Eigen::VectorXd>& action, Eigen::Ref<Eigen::VectorXd> observation) override;
  std::vector<std::string> stateNames() const override { return {"theta", "theta_dot"}; }
  std::vector<double> state() const override { return {theta_, thetaDot_}; }

 private:
  void observe(Eigen::Ref<Eigen::VectorXd> o) const;
  EnvSpec spec_;
  double theta_ = 0, thetaDot_ = 0;
  int steps_ = 0;
};

}  // namespace sparring
