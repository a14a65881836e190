#include "controllers/learning/losses.h"

#include <algorithm>
#include <cmath>

namespace sparring {

double clippedSurrogateLoss(const Eigen::RowVectorXd& logp, const Eigen::RowVectorXd& oldLogp, const Eigen::RowVectorXd& adv,
                            double clip, Eigen::RowVectorXd& dLogp) {
  const double m = static_cast<double>(logp.size());
  dLogp.resize(logp.size());
  double loss = 0;
  for (int k = 0; k < logp.size(); ++k) {
    const double ratio = std::exp(logp[k] - oldLogp[k]);
    const double unclipped = ratio * adv[k], clipped = std::clamp(ratio, 1 - clip, 1 + clip) * adv[k];
    loss -= std::min(unclipped, clipped) / m;
    // The gradient flows where the minimum takes the unclipped term.
    dLogp[k] = unclipped <= clipped ? -adv[k] * ratio / m : 0.0;
  }
  return loss;
}

double squaredErrorLoss(const Eigen::RowVectorXd& v, const Eigen::RowVectorXd& target, Eigen::RowVectorXd& dV) {
  const double m = static_cast<double>(v.size());
  dV = (v - target) / m;
  return 0.5 * (v - target).squaredNorm() / m;
}

double absoluteErrorLoss(const Eigen::RowVectorXd& v, const Eigen::RowVectorXd& target, Eigen::RowVectorXd& dV) {
  const double m = static_cast<double>(v.size());
  dV.resize(v.size());
  double loss = 0;
  for (int k = 0; k < v.size(); ++k) {
    const double e = v[k] - target[k];
    loss += std::abs(e) / m;
    dV[k] = e > 0 ? 1 / m : e < 0 ? -1 / m : 0.0;
  }
  return loss;
}

double weightedLikelihoodLoss(const Eigen::RowVectorXd& logp, const Eigen::RowVectorXd& w, Eigen::RowVectorXd& dLogp) {
  const double m = static_cast<double>(logp.size());
  dLogp = -w / m;
  return -(w.array() * logp.array()).sum() / m;
}

}  // namespace sparring
