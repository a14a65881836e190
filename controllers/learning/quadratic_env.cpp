#include "controllers/learning/quadratic_env.h"

namespace sparring {

QuadraticEnv::QuadraticEnv() {
  spec_.name = "quadratic2d";
  spec_.observations = 1;
  spec_.actions = 2;
  spec_.low = Eigen::VectorXd::Constant(2, -10);
  spec_.high = Eigen::VectorXd::Constant(2, 10);
  spec_.maxSteps = 1;
}

void QuadraticEnv::reset(uint64_t, Eigen::Ref<Eigen::VectorXd> observation) { observation.setZero(); }

StepResult QuadraticEnv::step(const Eigen::Ref<const Eigen::VectorXd>& action, Eigen::Ref<Eigen::VectorXd> observation) {
  last_ = action.head<2>().cwiseMax(-10).cwiseMin(10);
  if (!last_.allFinite()) last_.setZero();
  observation.setZero();
  StepResult r;
  r.reward = -(last_ - optimum()).squaredNorm();
  r.terminated = true;
  return r;
}

}  // namespace sparring
