#include "controllers/predictive_sampling.h"

#include <cmath>

namespace sparring {

PredictiveSampling::PredictiveSampling(int n, const OptimizerOptions& options) : Optimizer(n, options) {
  doReset(Eigen::VectorXd::Zero(n), Eigen::VectorXd::Ones(n));
}

void PredictiveSampling::doReset(const Eigen::VectorXd& mean, const Eigen::VectorXd& sigmas) {
  nominal_ = mean;
  sigmas_ = sigmas;
  sigma_ = std::exp(sigmas.array().log().mean());
}

void PredictiveSampling::sample(Eigen::MatrixXd& population) {
  population.col(0) = nominal_;
  for (int k = 1; k < lambda_; ++k)
    for (int i = 0; i < n_; ++i) population(i, k) = nominal_[i] + sigmas_[i] * standardNormal();
}

void PredictiveSampling::update(const Eigen::VectorXd&, const Eigen::VectorXi& ranking) {
  nominal_ = population_.col(ranking[0]);
}

}  // namespace sparring
