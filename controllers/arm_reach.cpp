#include "controllers/arm_reach.h"

#include <Eigen/Dense>
#include <algorithm>
#include <stdexcept>

#include "engine/pose.h"

namespace sparring {

namespace {
constexpr int kIterations = 12;
constexpr double kDamping = 0.05;   // m: keeps steps sane near singular (stretched) arms
constexpr double kProbe = 1e-4;     // rad: the finite-difference step of the Jacobian
}  // namespace

ArmReach::ArmReach(const CharacterDef& character, int effector, int joints) : effector_(effector) {
  if (effector < 0 || effector >= static_cast<int>(character.effectors.size())) throw std::invalid_argument("ArmReach: no such effector");
  int bone = character.effectors[effector].bone;
  for (int n = 0; n < joints; ++n) {
    const auto it = std::find_if(character.joints.begin(), character.joints.end(), [&](const JointDef& j) { return j.child == bone; });
    if (it == character.joints.end()) break;
    const int j = static_cast<int>(it - character.joints.begin());
    for (int d = 0; d < dofCountOf(it->type); ++d) {
      dofs_.push_back(character.firstDofOfJoint(j) + d);
      lo_.push_back(it->dofs[d].lo), hi_.push_back(it->dofs[d].hi);
    }
    bone = it->parent;
  }
}

std::vector<double> ArmReach::solve(World& scratch, const WorldState& now, int c, const Eigen::Vector3d& target) const {
  scratch.restore(now);
  CharacterPose pose = currentPose(scratch, c);
  std::fill(pose.rates.begin(), pose.rates.end(), 0.0);
  const int n = static_cast<int>(dofs_.size());
  auto reach = [&](const CharacterPose& p) {
    setPose(scratch, c, p);
    return scratch.effectorPosition(c, effector_);
  };
  Eigen::MatrixXd J(3, n);
  for (int it = 0; it < kIterations; ++it) {
    const Eigen::Vector3d at = reach(pose), error = target - at;
    if (error.norm() < 1e-3) break;
    for (int i = 0; i < n; ++i) {
      CharacterPose probe = pose;
      probe.angles[dofs_[i]] += kProbe;
      J.col(i) = (reach(probe) - at) / kProbe;
    }
    const Eigen::Matrix3d A = J * J.transpose() + kDamping * kDamping * Eigen::Matrix3d::Identity();
    const Eigen::VectorXd step = J.transpose() * A.ldlt().solve(error);
    for (int i = 0; i < n; ++i) pose.angles[dofs_[i]] = std::clamp(pose.angles[dofs_[i]] + step[i], lo_[i], hi_[i]);
  }
  return pose.angles;
}

}  // namespace sparring
