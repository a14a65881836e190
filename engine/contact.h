#pragma once
// One contact point of the last physics step, for damage and analysis.
#include <Eigen/Core>

namespace sparring {

struct ContactSide {
  int character = -1;  // -1: the ground
  int bone = -1;
  bool isGround() const { return character < 0; }
};

struct Contact {
  ContactSide a, b;                 // a: the lower body index; b: the other body or the ground
  Eigen::Vector3d position{0, 0, 0};
  Eigen::Vector3d normal{0, 0, 1};  // unit, points from b into a
  double depth = 0;
  double normalImpulse = 0;         // N s delivered along the normal during the step
  Eigen::Vector3d relativeVelocity{0, 0, 0};  // a's point velocity minus b's, before the step
  double approachSpeed = 0;         // max(0, -relativeVelocity . normal)
};

}  // namespace sparring
