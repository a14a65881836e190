#pragma once
// The policy-gradient losses, each returning its value and its gradient with respect
// to its inputs (so tests can check them against finite differences). M = batch size.
#include <Eigen/Core>

namespace sparring {

// PPO's clipped surrogate, negated and averaged: -1/M sum min(r A, clip(r, 1-e, 1+e) A)
// with r = exp(logp - oldLogp). dLogp gets the gradient (zero where the clip is active).
double clippedSurrogateLoss(const Eigen::RowVectorXd& logp, const Eigen::RowVectorXd& oldLogp, const Eigen::RowVectorXd& adv,
                            double clip, Eigen::RowVectorXd& dLogp);

// 1/(2M) sum (v - target)^2.
double squaredErrorLoss(const Eigen::RowVectorXd& v, const Eigen::RowVectorXd& target, Eigen::RowVectorXd& dV);

// 1/M sum |v - target|, PPO-CMA's critic loss: its gradient does not grow with the
// error, so unnormalized returns in the hundreds train at the same rate as small ones.
// The derivative at v == target is taken as 0.
double absoluteErrorLoss(const Eigen::RowVectorXd& v, const Eigen::RowVectorXd& target, Eigen::RowVectorXd& dV);

// PPO-CMA's advantage-weighted likelihood: -1/M sum w logp (w >= 0).
double weightedLikelihoodLoss(const Eigen::RowVectorXd& logp, const Eigen::RowVectorXd& w, Eigen::RowVectorXd& dLogp);

}  // namespace sparring
