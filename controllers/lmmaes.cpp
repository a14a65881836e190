#include "controllers/lmmaes.h"

#include <algorithm>
#include <cmath>

namespace sparring {

LmMaEs::LmMaEs(int n, const OptimizerOptions& options) : Optimizer(n, options) {
  mu_ = lambda_ / 2;
  m_ = 4 + static_cast<int>(std::floor(3 * std::log(n)));
  weights_.resize(mu_);
  for (int i = 0; i < mu_; ++i) weights_[i] = std::log(mu_ + 0.5) - std::log(i + 1.0);
  weights_ /= weights_.sum();
  muEff_ = 1 / weights_.squaredNorm();
  // The published rates (2 lambda / n, lambda / (4^i n)) exceed 1 when n < 2 lambda,
  // which makes the paths unstable; they are capped there (unchanged for larger n).
  cSigma_ = std::min(2.0 * lambda_ / n, kMaxRate);
  cd_.resize(m_);
  cc_.resize(m_);
  for (int i = 0; i < m_; ++i) {
    cd_[i] = std::min(1 / (std::pow(1.5, i) * n), kMaxRate);
    cc_[i] = std::min(lambda_ / (std::pow(4.0, i) * n), kMaxRate);
  }
  M_.resize(n, m_);
  Z_.resize(n, lambda_);
  D_.resize(n, lambda_);
  zw_.resize(n);
  dw_.resize(n);
  doReset(Eigen::VectorXd::Zero(n), Eigen::VectorXd::Ones(n));
}

void LmMaEs::doReset(const Eigen::VectorXd& mean, const Eigen::VectorXd& sigmas) {
  sigma_ = std::exp(sigmas.array().log().mean());
  scale_ = sigmas / sigma_;
  mean_ = mean;
  ps_ = Eigen::VectorXd::Zero(n_);
  M_.setZero();
  updates_ = 0;
}

void LmMaEs::transform(Eigen::Ref<Eigen::VectorXd> d) const {
  const int used = static_cast<int>(std::min<long>(updates_, m_));
  for (int j = 0; j < used; ++j) d = (1 - cd_[j]) * d + cd_[j] * M_.col(j) * M_.col(j).dot(d);
}

void LmMaEs::sample(Eigen::MatrixXd& population) {
  for (int k = 0; k < lambda_; ++k) {
    for (int i = 0; i < n_; ++i) Z_(i, k) = standardNormal();
    auto d = D_.col(k);
    d = Z_.col(k);
    transform(d);
    population.col(k) = mean_ + sigma_ * scale_.cwiseProduct(d);
  }
}

void LmMaEs::update(const Eigen::VectorXd& /*fitness*/, const Eigen::VectorXi& ranking) {
  // An injected or repaired candidate has no sample behind it: recover its step d and
  // use it as z too (the transform is close to identity along most directions), and
  // clip its length like CMA-ES does.
  const double maxNorm = std::sqrt(static_cast<double>(n_)) + 2.0 * n_ / (n_ + 2);
  zw_.setZero();
  dw_.setZero();
  for (int r = 0; r < mu_; ++r) {
    const int k = ranking[r];
    if (injected()[k]) {
      D_.col(k) = ((population_.col(k) - mean_) / sigma_).cwiseQuotient(scale_);
      const double norm = D_.col(k).norm();
      if (norm > maxNorm) D_.col(k) *= maxNorm / norm;
      Z_.col(k) = D_.col(k);
    }
    zw_ += weights_[r] * Z_.col(k);
    dw_ += weights_[r] * D_.col(k);
  }
  mean_ += sigma_ * scale_.cwiseProduct(dw_);
  ps_ = (1 - cSigma_) * ps_ + std::sqrt(muEff_ * cSigma_ * (2 - cSigma_)) * zw_;
  for (int j = 0; j < m_; ++j)
    M_.col(j) = (1 - cc_[j]) * M_.col(j) + std::sqrt(muEff_ * cc_[j] * (2 - cc_[j])) * zw_;
  sigma_ *= std::exp(std::min(1.0, cSigma_ / 2 * (ps_.squaredNorm() / n_ - 1)));
  ++updates_;
}

StopReason LmMaEs::checkStop() const {
  if (sigma_ * scale_.maxCoeff() < options_.tolX) return StopReason::TolX;
  return StopReason::None;
}

}  // namespace sparring
