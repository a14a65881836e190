#include "engine/joint_angles.h"

#include <algorithm>
#include <cmath>

namespace sparring {

BallJointAngles ballJointAngles(const Eigen::Matrix3d& parentR, const Eigen::Matrix3d& childR,
                                const Eigen::Matrix3d& jointFrame, const Eigen::Matrix3d& restRelative) {
  // M = E^T (P^T C Q0^T) E = Rx(a0) Ry(a1) Rz(a2)
  Eigen::Matrix3d M = jointFrame.transpose() * (parentR.transpose() * childR * restRelative.transpose()) * jointFrame;
  BallJointAngles out;
  out.angle[1] = std::asin(std::clamp(M(0, 2), -1.0, 1.0));
  out.angle[0] = std::atan2(-M(1, 2), M(2, 2));
  out.angle[2] = std::atan2(-M(0, 1), M(0, 0));
  const double c0 = std::cos(out.angle[0]), s0 = std::sin(out.angle[0]);
  const double c1 = std::cos(out.angle[1]), s1 = std::sin(out.angle[1]);
  const Eigen::Matrix3d frame = parentR * jointFrame;
  out.axis[0] = frame.col(0);
  out.axis[1] = frame * Eigen::Vector3d(0, c0, s0);                 // Rx(a0) e_y
  out.axis[2] = frame * Eigen::Vector3d(s1, -s0 * c1, c0 * c1);     // Rx(a0) Ry(a1) e_z
  return out;
}

Eigen::Vector3d ballJointRates(const BallJointAngles& a, const Eigen::Vector3d& w) {
  // w = r0 a0 + r1 a1 + r2 a2, with a1 orthogonal to a0 and a2, and a0 . a2 = sin(a1).
  const double r1 = w.dot(a.axis[1]);
  const Eigen::Vector3d rest = w - r1 * a.axis[1];
  const double s = a.axis[0].dot(a.axis[2]);
  const double det = 1.0 - s * s;
  const double p0 = rest.dot(a.axis[0]), p2 = rest.dot(a.axis[2]);
  return {(p0 - s * p2) / det, r1, (p2 - s * p0) / det};
}

}  // namespace sparring
