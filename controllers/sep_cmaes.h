#pragma once
// Separable CMA-ES (Ros & Hansen, "A Simple Modification in CMA-ES Achieving Linear
// Time and Space Complexity", PPSN 2008; pycma's CMA_diagonal): CMA-ES with a diagonal
// covariance, whose learning rates c1 and cmu are raised by (n + 2) / 3 since only n
// entries are learned. O(n) per candidate, so thousands of dimensions are cheap (the
// LLC paper's offline trajectory optimization: 4 s of targets at popsize 32). On
// separable problems it learns the scaling faster than full CMA-ES; on rotated ones it
// cannot learn the correlations.
#include "controllers/optimizer.h"
#include "controllers/step_size_path.h"

namespace sparring {

class SepCmaEs final : public Optimizer {
 public:
  SepCmaEs(int dimension, const OptimizerOptions& options);

  const Eigen::VectorXd& mean() const override { return mean_; }
  double sigma() const override { return sigma_; }
  const Eigen::VectorXd& variances() const { return C_; }  // the diagonal of C
  double c1() const { return c1_; }
  double cmu() const { return cmu_; }

 protected:
  void doReset(const Eigen::VectorXd& mean, const Eigen::VectorXd& sigmas) override;
  void doRecenter(const Eigen::VectorXd& mean) override { mean_ = mean; }
  void sample(Eigen::MatrixXd& population) override;
  void update(const Eigen::VectorXd& fitness, const Eigen::VectorXi& ranking) override;
  StopReason checkStop() const override;

 private:
  int mu_;
  Eigen::VectorXd weights_;  // mu positive weights summing to 1
  double muEff_, cc_, c1_, cmu_;
  StepSizePath stepSize_;
  double sigma_ = 1;
  Eigen::VectorXd mean_, pc_, C_, D_;  // C_: variances, D_ = sqrt(C_)
  Eigen::MatrixXd Y_;                       // scratch: ranked steps
  Eigen::VectorXd yw_, whitened_;
};

}  // namespace sparring
