#include "controllers/sep_cmaes.h"

#include <algorithm>
#include <cmath>

namespace sparring {

SepCmaEs::SepCmaEs(int n, const OptimizerOptions& options) : Optimizer(n, options) {
  const int lambda = lambda_;
  mu_ = lambda / 2;
  weights_.resize(mu_);
  for (int i = 0; i < mu_; ++i) weights_[i] = std::log((lambda + 1) / 2.0) - std::log(i + 1.0);
  weights_ /= weights_.sum();
  muEff_ = 1 / weights_.squaredNorm();
  stepSize_ = StepSizePath(n, muEff_);
  cc_ = (4 + muEff_ / n) / (n + 4 + 2 * muEff_ / n);
  // The full CMA-ES rates, raised by (n + 2) / 3 for the n parameters of a diagonal.
  const double alphaCov = 2, raise = (n + 2) / 3.0;
  c1_ = std::min(1.0, raise * alphaCov / ((n + 1.3) * (n + 1.3) + muEff_));
  cmu_ = std::min(1 - c1_, raise * alphaCov * (muEff_ - 2 + 1 / muEff_) / ((n + 2) * (n + 2) + alphaCov * muEff_ / 2));
  Y_.resize(n, lambda);
  doReset(Eigen::VectorXd::Zero(n), Eigen::VectorXd::Ones(n));
}

void SepCmaEs::doReset(const Eigen::VectorXd& mean, const Eigen::VectorXd& sigmas) {
  sigma_ = std::exp(sigmas.array().log().mean());
  mean_ = mean;
  stepSize_.reset();
  pc_ = Eigen::VectorXd::Zero(n_);
  D_ = sigmas / sigma_;
  C_ = D_.array().square();
}

void SepCmaEs::sample(Eigen::MatrixXd& population) {
  for (int k = 0; k < lambda_; ++k)
    for (int i = 0; i < n_; ++i) population(i, k) = mean_[i] + sigma_ * D_[i] * standardNormal();
}

void SepCmaEs::update(const Eigen::VectorXd& /*fitness*/, const Eigen::VectorXi& ranking) {
  for (int r = 0; r < mu_; ++r)
    candidateStep(ranking[r], mean_, sigma_, Y_.col(r), [this](const auto& y) { return (y.array() / D_.array()).matrix().norm(); });
  yw_.noalias() = Y_.leftCols(mu_) * weights_;
  mean_ += sigma_ * yw_;
  whitened_ = (yw_.array() / D_.array()).matrix();
  const bool hSigma = stepSize_.update(whitened_, generation());
  pc_ = (1 - cc_) * pc_;
  if (hSigma) pc_ += std::sqrt(cc_ * (2 - cc_) * muEff_) * yw_;
  const double deltaH = hSigma ? 0 : cc_ * (2 - cc_);
  Eigen::ArrayXd rankMu = Eigen::ArrayXd::Zero(n_);
  for (int r = 0; r < mu_; ++r) rankMu += weights_[r] * Y_.col(r).array().square();
  C_ = ((1 + c1_ * deltaH - c1_ - cmu_) * C_.array() + c1_ * pc_.array().square() + cmu_ * rankMu).matrix();
  D_ = C_.cwiseMax(1e-300).cwiseSqrt();
  sigma_ *= stepSize_.sigmaFactor();
}

StopReason SepCmaEs::checkStop() const {
  const double dmax = D_.maxCoeff(), dmin = D_.minCoeff();
  if (dmax * dmax / (dmin * dmin) > options_.maxCondition) return StopReason::Condition;
  const double maxStep = sigma_ * std::max(pc_.cwiseAbs().maxCoeff(), D_.maxCoeff());
  if (maxStep < options_.tolX) return StopReason::TolX;
  return StopReason::None;
}

}  // namespace sparring
