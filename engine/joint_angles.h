#pragma once
// Ball-joint angle convention.
//
// A ball joint has a frame E = [e0 e1 e2] (orthonormal, right-handed, fixed in the
// parent bone). Let D be the child's rotation away from its rest orientation,
// expressed in the parent frame. Its angles (a0, a1, a2) are the intrinsic Euler
// angles with D = E Rx(a0) Ry(a1) Rz(a2) E^T: first about e0 (fixed in the parent),
// then about the once-rotated e1, then about e2 (fixed in the child). All zero in the
// rest pose. Positive angles rotate the child positively (right-hand rule) about the
// world axes returned below, which are also the axes the joint's motors and stops act
// on, so observed angles, commanded targets and joint limits share one convention.
// a1 is kept within [-80, 80] degrees by the loader (the decomposition is singular at 90).
#include <Eigen/Core>

namespace sparring {

struct BallJointAngles {
  double angle[3];
  Eigen::Vector3d axis[3];  // world-frame rotation axes a0, a1, a2
};

// parentR, childR: world rotations. jointFrame: E in the parent's local frame.
// restRelative: parentR^T childR in the rest pose.
BallJointAngles ballJointAngles(const Eigen::Matrix3d& parentR, const Eigen::Matrix3d& childR,
                                const Eigen::Matrix3d& jointFrame, const Eigen::Matrix3d& restRelative);

// Euler angle rates from the child's angular velocity relative to the parent (world).
Eigen::Vector3d ballJointRates(const BallJointAngles& angles, const Eigen::Vector3d& relativeOmega);

}  // namespace sparring
