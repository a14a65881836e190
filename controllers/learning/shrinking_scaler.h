#pragma once
// The observation scaler of PPO-CMA's code (after Pat Coady's): no centring, and a
// per-dimension scale that only ever shrinks, the smallest 1 / (2 rms + 0.001) seen,
// where rms is over the mean of each iteration's E[x^2] (iterations weighted alike).
// It is updated once per iteration, so the states of earlier iterations kept for the
// variance history stay on nearly the scale the network saw them at. Policies use it
// through the RunningNormalizer it is equivalent to (mean 0, sd 1 / scale).
#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "controllers/learning/running_norm.h"

namespace sparring {

class ShrinkingScaler {
 public:
  ShrinkingScaler() = default;
  explicit ShrinkingScaler(int size)
      : squareMean_(Eigen::VectorXd::Zero(size)), scale_(Eigen::VectorXd::Ones(size)) {}

  // Columns are one iteration's states.
  void update(const Eigen::MatrixXd& batch) {
    if (batch.cols() == 0) return;
    ++updates_;
    const double weight = 1.0 / static_cast<double>(updates_);
    squareMean_ = (1 - weight) * squareMean_ + weight * batch.array().square().rowwise().mean().matrix();
    scale_ = scale_.cwiseMin((1.0 / (2.0 * squareMean_.array().sqrt() + 0.001)).matrix());
  }
  // The same map as a normalizer: x * scale (its clip at 10 sd is never reached in practice).
  RunningNormalizer normalizer() const {
    RunningNormalizer n(static_cast<int>(scale_.size()));
    n.mean().setZero();
    n.variance() = (scale_.array().inverse().square() - 1e-8).cwiseMax(0).matrix();
    n.count() = std::max<long>(1, updates_);
    return n;
  }

  const Eigen::VectorXd& squareMean() const { return squareMean_; }
  const Eigen::VectorXd& scale() const { return scale_; }
  long updates() const { return updates_; }
  // Restores a saved state (a checkpoint); the caller validates the sizes.
  void restore(Eigen::VectorXd squareMean, Eigen::VectorXd scale, long updates) {
    squareMean_ = std::move(squareMean), scale_ = std::move(scale), updates_ = updates;
  }

 private:
  Eigen::VectorXd squareMean_, scale_;
  long updates_ = 0;
};

}  // namespace sparring
