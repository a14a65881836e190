#include "controllers/cmaes.h"

#include <algorithm>
#include <cmath>

namespace sparring {

CmaEs::CmaEs(int n, const OptimizerOptions& options) : Optimizer(n, options), eigen_(n) {
  const int lambda = lambda_;
  mu_ = lambda / 2;
  Eigen::VectorXd raw(lambda);
  for (int i = 0; i < lambda; ++i) raw[i] = std::log((lambda + 1) / 2.0) - std::log(i + 1.0);
  const double sumPos = raw.head(mu_).sum();
  muEff_ = sumPos * sumPos / raw.head(mu_).squaredNorm();

  stepSize_ = StepSizePath(n, muEff_);
  cc_ = (4 + muEff_ / n) / (n + 4 + 2 * muEff_ / n);
  const double alphaCov = 2;
  c1_ = alphaCov / ((n + 1.3) * (n + 1.3) + muEff_);
  cmu_ = std::min(1 - c1_, alphaCov * (muEff_ - 2 + 1 / muEff_) / ((n + 2) * (n + 2) + alphaCov * muEff_ / 2));

  weights_ = Eigen::VectorXd::Zero(lambda);
  weights_.head(mu_) = raw.head(mu_) / sumPos;
  if (options.activeCovariance && lambda - mu_ > 0) {
    const auto neg = raw.tail(lambda - mu_);
    const double sumNeg = -neg.sum();
    const double muEffNeg = sumNeg * sumNeg / neg.squaredNorm();
    const double alphaMu = 1 + c1_ / cmu_;
    const double alphaMuEff = 1 + 2 * muEffNeg / (muEff_ + 2);
    const double alphaPosDef = (1 - c1_ - cmu_) / (n * cmu_);
    weights_.tail(lambda - mu_) = std::min({alphaMu, alphaMuEff, alphaPosDef}) * neg / sumNeg;
  }
  sumWeights_ = weights_.sum();
  decompositionGap_ = options.eigenGapMultiplier * lambda / ((c1_ + cmu_) * n * 10);

  Z_.resize(n, lambda);
  scaled_.resize(n, lambda);
  rotated_.resize(n);
  Y_.resize(n, lambda);
  Yw_.resize(n, lambda);
  yw_.resize(n);
  tmp_.resize(n);
  doReset(Eigen::VectorXd::Zero(n), Eigen::VectorXd::Ones(n));
}

void CmaEs::doReset(const Eigen::VectorXd& mean, const Eigen::VectorXd& sigmas) {
  // Per-coordinate sigmas: sigma = their geometric scale, C = diag((s_i / sigma)^2).
  sigma_ = std::exp(sigmas.array().log().mean());
  mean_ = mean;
  oldMean_ = mean;
  stepSize_.reset();
  pc_ = Eigen::VectorXd::Zero(n_);
  D_ = sigmas / sigma_;
  C_ = D_.array().square().matrix().asDiagonal();
  B_ = Eigen::MatrixXd::Identity(n_, n_);
  BD_ = D_.asDiagonal();
  evaluationsAtDecomposition_ = evaluationsSeen_ = 0;
}

void CmaEs::sample(Eigen::MatrixXd& population) {
  for (int k = 0; k < lambda_; ++k)
    for (int i = 0; i < n_; ++i) Z_(i, k) = standardNormal();
  Y_.noalias() = BD_ * Z_;
  population = (sigma_ * Y_).colwise() + mean_;
}

void CmaEs::update(const Eigen::VectorXd& /*fitness*/, const Eigen::VectorXi& ranking) {
  // Steps of the candidates as evaluated, in rank order; injected or repaired ones clipped.
  for (int r = 0; r < lambda_; ++r)
    candidateStep(ranking[r], mean_, sigma_, Yw_.col(r), [this](const auto& y) { return mahalanobisNorm(y); });
  yw_.noalias() = Yw_.leftCols(mu_) * weights_.head(mu_);
  oldMean_ = mean_;
  mean_ += sigma_ * yw_;

  whiten(yw_, tmp_);
  const bool hSigma = stepSize_.update(tmp_, generation());
  pc_ = (1 - cc_) * pc_;
  if (hSigma) pc_ += std::sqrt(cc_ * (2 - cc_) * muEff_) * yw_;

  // Rank-mu with weights w°: negative weights rescaled by n / |C^-1/2 y|^2.
  const double deltaH = hSigma ? 0 : cc_ * (2 - cc_);
  // Only C's lower triangle is maintained (the eigensolver reads just that): the
  // rank-mu update is one symmetric rank-k update of the sqrt(w)-scaled steps.
  C_ *= 1 + c1_ * deltaH - c1_ - cmu_ * sumWeights_;
  C_.selfadjointView<Eigen::Lower>().rankUpdate(pc_, c1_);
  for (int r = 0; r < lambda_; ++r) {
    double wr = weights_[r];
    if (wr < 0) {
      const double m = mahalanobisNorm(Yw_.col(r));
      wr *= n_ / std::max(m * m, 1e-300);
    }
    scaled_.col(r) = std::sqrt(std::abs(wr)) * Yw_.col(r);
  }
  C_.selfadjointView<Eigen::Lower>().rankUpdate(scaled_.leftCols(mu_), cmu_);
  if (lambda_ > mu_ && weights_[lambda_ - 1] < 0)
    C_.selfadjointView<Eigen::Lower>().rankUpdate(scaled_.rightCols(lambda_ - mu_), -cmu_);

  sigma_ *= stepSize_.sigmaFactor();

  evaluationsSeen_ += lambda_;
  if (evaluationsSeen_ - evaluationsAtDecomposition_ >= decompositionGap_) decompose();
}

void CmaEs::decompose() {
  evaluationsAtDecomposition_ = evaluationsSeen_;
  eigen_.compute(C_);  // reads the lower triangle
  B_ = eigen_.eigenvectors();
  D_ = eigen_.eigenvalues().cwiseMax(1e-300).cwiseSqrt();
  BD_ = B_ * D_.asDiagonal();
}

void CmaEs::whiten(const Eigen::VectorXd& y, Eigen::VectorXd& out) {
  // C^-1/2 y = B D^-1 B^T y, in O(n^2) without forming C^-1/2.
  rotated_.noalias() = B_.transpose() * y;
  rotated_.array() /= D_.array();
  out.noalias() = B_ * rotated_;
}

double CmaEs::mahalanobisNorm(const Eigen::Ref<const Eigen::VectorXd>& y) {
  rotated_.noalias() = B_.transpose() * y;
  return (rotated_.array() / D_.array()).matrix().norm();
}

double CmaEs::conditionNumber() const {
  const double dmax = D_.maxCoeff(), dmin = D_.minCoeff();
  return dmax * dmax / (dmin * dmin);
}

StopReason CmaEs::checkStop() const {
  if (conditionNumber() > options_.maxCondition) return StopReason::Condition;
  const double maxStep = sigma_ * std::max(pc_.cwiseAbs().maxCoeff(), C_.diagonal().cwiseSqrt().maxCoeff());
  if (maxStep < options_.tolX) return StopReason::TolX;
  return StopReason::None;
}

}  // namespace sparring
