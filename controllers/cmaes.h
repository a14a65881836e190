#pragma once
// CMA-ES with the defaults of Hansen, "The CMA Evolution Strategy: A Tutorial"
// (arXiv:1604.00772): log weights, cumulative step-size adaptation with the h_sigma
// stall, rank-one and rank-mu covariance updates, optional active CMA (negative
// weights), and a lazy eigendecomposition of C (the tutorial's schedule of every
// lambda / ((c1 + cmu) n 10) evaluations, times OptimizerOptions::eigenGapMultiplier).
// Injected and repaired candidates have their steps clipped to Mahalanobis norm sqrt(n) + 2n/(n+2) before they enter the update.
#include <Eigen/Eigenvalues>

#include "controllers/optimizer.h"
#include "controllers/step_size_path.h"

namespace sparring {

class CmaEs final : public Optimizer {
 public:
  CmaEs(int dimension, const OptimizerOptions& options);

  const Eigen::VectorXd& mean() const override { return mean_; }
  double sigma() const override { return sigma_; }
  Eigen::MatrixXd covariance() const { return C_.selfadjointView<Eigen::Lower>(); }
  double conditionNumber() const;
  double muEff() const { return muEff_; }

 protected:
  void doReset(const Eigen::VectorXd& mean, const Eigen::VectorXd& sigmas) override;
  void doRecenter(const Eigen::VectorXd& mean) override { mean_ = mean; }
  void sample(Eigen::MatrixXd& population) override;
  void update(const Eigen::VectorXd& fitness, const Eigen::VectorXi& ranking) override;
  StopReason checkStop() const override;

 private:
  void decompose();
  void whiten(const Eigen::VectorXd& y, Eigen::VectorXd& out);       // C^-1/2 y
  double mahalanobisNorm(const Eigen::Ref<const Eigen::VectorXd>& y);  // |C^-1/2 y|

  int mu_;
  Eigen::VectorXd weights_;  // lambda entries: mu positive, the rest negative (active) or zero
  double muEff_, cc_, c1_, cmu_, sumWeights_;
  StepSizePath stepSize_;
  double sigma_ = 1;
  Eigen::VectorXd mean_, pc_, D_;
  Eigen::MatrixXd C_, B_, BD_;
  Eigen::MatrixXd Z_, Y_, Yw_, scaled_;  // scratch: normals, steps, ranked steps, sqrt(w) * ranked steps
  Eigen::VectorXd yw_, tmp_, oldMean_, rotated_;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen_;
  long evaluationsAtDecomposition_ = 0, evaluationsSeen_ = 0;
  double decompositionGap_;
};

}  // namespace sparring
