#include "controllers/boxer_tasks.h"

namespace sparring {

Eigen::Vector3d drawReachTarget(const CharacterDef& boxer, int hand, const std::function<double()>& u) {
  const JointDef& shoulder = boxer.joints[boxer.jointIndex(hand == 0 ? "shoulder_l" : "shoulder_r")];
  for (;;) {
    Eigen::Vector3d d(u() * 0.8 + 0.2, (u() - 0.5) * 1.4, (u() - 0.5) * 1.4);
    const Eigen::Vector3d target = shoulder.anchor + (0.3 + 0.25 * u()) * d.normalized();
    const double side = hand == 0 ? target.y() : -target.y();
    if (target.x() > 0.2 && target.x() < 0.55 && target.z() > 1.05 && target.z() < 1.8 && side > -0.05) return target;
  }
}

}  // namespace sparring
