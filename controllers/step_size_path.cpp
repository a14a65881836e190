#include "controllers/step_size_path.h"

#include <algorithm>
#include <cmath>

namespace sparring {

StepSizePath::StepSizePath(int n, double muEff)
    : n_(n), muEff_(muEff), path_(Eigen::VectorXd::Zero(n)) {
  cSigma_ = (muEff + 2) / (n + muEff + 5);
  dSigma_ = 1 + 2 * std::max(0.0, std::sqrt((muEff - 1) / (n + 1)) - 1) + cSigma_;
  chiN_ = std::sqrt(n) * (1 - 1.0 / (4 * n) + 1.0 / (21.0 * n * n));
}

bool StepSizePath::update(const Eigen::VectorXd& whitenedMeanStep, long generation) {
  path_ = (1 - cSigma_) * path_ + std::sqrt(cSigma_ * (2 - cSigma_) * muEff_) * whitenedMeanStep;
  pathNorm_ = path_.norm();
  const double g = static_cast<double>(generation + 1);
  return pathNorm_ / std::sqrt(1 - std::pow(1 - cSigma_, 2 * g)) < (1.4 + 2.0 / (n_ + 1)) * chiN_;
}

double StepSizePath::sigmaFactor() const {
  return std::exp(std::min(1.0, (cSigma_ / dSigma_) * (pathNorm_ / chiN_ - 1)));
}

}  // namespace sparring
