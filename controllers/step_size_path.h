#pragma once
// Cumulative step-size adaptation (CSA), the sigma rule CMA-ES and sep-CMA-ES share
// (Hansen, "The CMA Evolution Strategy: A Tutorial", 2016, eqs. 31-32 and the h_sigma
// stall of eq. 24): an evolution path of whitened mean steps, and sigma grows when the
// path is longer than a random walk's (E|N(0, I)| = chiN) and shrinks when shorter.
#include <Eigen/Core>

namespace sparring {

class StepSizePath {
 public:
  StepSizePath() = default;
  StepSizePath(int n, double muEff);

  void reset() { path_.setZero(); }
  // Moves the path by the whitened weighted mean step C^-1/2 <y>_w of generation
  // `generation` (0-based). Returns h_sigma: false while the path is so long that the
  // covariance path should stall, so a fast sigma increase does not stretch C too.
  bool update(const Eigen::VectorXd& whitenedMeanStep, long generation);
  // sigma *= sigmaFactor() after update(); capped at e per generation.
  double sigmaFactor() const;
  double cSigma() const { return cSigma_; }

 private:
  int n_ = 0;
  double muEff_ = 1, cSigma_ = 0, dSigma_ = 1, chiN_ = 1, pathNorm_ = 0;
  Eigen::VectorXd path_;
};

}  // namespace sparring
