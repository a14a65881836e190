#pragma once
// LM-MA-ES: Loshchilov, Glasmachers and Beyer, "Large Scale Black-box Optimization
// by Limited-Memory Matrix Adaptation" (2018). Instead of a covariance matrix it keeps
// m = 4 + floor(3 ln n) direction vectors, so a sample costs O(m n) and memory is O(m n).
#include "controllers/optimizer.h"

namespace sparring {

class LmMaEs final : public Optimizer {
 public:
  LmMaEs(int dimension, const OptimizerOptions& options);

  const Eigen::VectorXd& mean() const override { return mean_; }
  double sigma() const override { return sigma_; }
  int memory() const { return m_; }

 protected:
  void doReset(const Eigen::VectorXd& mean, const Eigen::VectorXd& sigmas) override;
  void sample(Eigen::MatrixXd& population) override;
  void update(const Eigen::VectorXd& fitness, const Eigen::VectorXi& ranking) override;
  StopReason checkStop() const override;

 private:
  void transform(Eigen::Ref<Eigen::VectorXd> d) const;  // apply the direction vectors

  static constexpr double kMaxRate = 0.9;
  int mu_, m_;
  Eigen::VectorXd weights_, cd_, cc_;
  double muEff_, cSigma_, sigma_ = 1;
  Eigen::VectorXd mean_, ps_, scale_;  // scale_: per-coordinate initial sigmas / sigma
  Eigen::MatrixXd M_;                  // n x m direction vectors
  Eigen::MatrixXd Z_, D_;              // scratch: normals, transformed steps
  Eigen::VectorXd zw_, dw_;
  long updates_ = 0;
};

}  // namespace sparring
