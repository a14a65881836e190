#pragma once
// Predictive sampling (the MuJoCo MPC baseline): Gaussian noise of fixed scale around
// a nominal; the nominal itself is always candidate 0; the best candidate becomes the
// next nominal.
#include "controllers/optimizer.h"

namespace sparring {

class PredictiveSampling final : public Optimizer {
 public:
  PredictiveSampling(int dimension, const OptimizerOptions& options);

  const Eigen::VectorXd& mean() const override { return nominal_; }
  double sigma() const override { return sigma_; }

 protected:
  void doReset(const Eigen::VectorXd& mean, const Eigen::VectorXd& sigmas) override;
  void sample(Eigen::MatrixXd& population) override;
  void update(const Eigen::VectorXd& fitness, const Eigen::VectorXi& ranking) override;

 private:
  Eigen::VectorXd nominal_, sigmas_;
  double sigma_ = 1;
};

}  // namespace sparring
