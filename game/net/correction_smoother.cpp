#include "game/net/correction_smoother.h"

#include <cmath>

namespace sparring {
namespace {

Eigen::Quaterniond quat(const BodyState& b) { return {b.quaternion[0], b.quaternion[1], b.quaternion[2], b.quaternion[3]}; }

void setOrientation(BodyState& b, const Eigen::Quaterniond& q) {
  b.quaternion[0] = q.w(), b.quaternion[1] = q.x(), b.quaternion[2] = q.y(), b.quaternion[3] = q.z();
  const Eigen::Matrix3d r = q.toRotationMatrix();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) b.rotation[4 * i + j] = r(i, j);
    b.rotation[4 * i + 3] = 0;
  }
}

}  // namespace

WorldState CorrectionSmoother::smooth(const WorldState& predicted, double dt) {
  WorldState out = predicted;
  offset_ = 0;
  if (shown_.bodies.size() == predicted.bodies.size() && dt > 0) {
    const double keep = std::exp(-dt / tau_);
    for (size_t i = 0; i < out.bodies.size(); ++i) {
      const BodyState& last = shown_.bodies[i];
      BodyState& b = out.bodies[i];
      // Where the drawn body was heading.
      const Eigen::Vector3d heading = Eigen::Map<const Eigen::Vector3d>(last.position) + dt * Eigen::Map<const Eigen::Vector3d>(last.linearVelocity);
      const Eigen::Vector3d w = Eigen::Map<const Eigen::Vector3d>(last.angularVelocity);
      Eigen::Quaterniond turned = quat(last);
      if (w.norm() > 0) turned = Eigen::Quaterniond(Eigen::AngleAxisd(w.norm() * dt, w.normalized())) * turned;
      const Eigen::Vector3d gap = heading - Eigen::Map<const Eigen::Vector3d>(b.position);
      if (gap.norm() > snap_) continue;  // a reset, not a correction
      const Eigen::Vector3d offset = keep * gap;
      for (int k = 0; k < 3; ++k) b.position[k] += offset[k];
      const Eigen::Quaterniond q = quat(b).normalized();
      const Eigen::Quaterniond towards = turned.normalized();
      setOrientation(b, q.slerp(keep, towards.dot(q) < 0 ? Eigen::Quaterniond(-towards.coeffs()) : towards));
      offset_ = std::max(offset_, offset.norm());
    }
  }
  shown_ = out;
  return out;
}

}  // namespace sparring
