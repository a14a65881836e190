#pragma once
// A character's state from its root's pose and its joint angles: forward kinematics down
// the joint tree, so exploration and reset distributions can set states no simulation
// reached (the LLC paper's contact-based exploration: random joint angles, root
// rotations and velocities near the ground).
#include <Eigen/Core>
#include <vector>

#include "engine/world.h"

namespace sparring {

struct CharacterPose {
  Eigen::Vector3d rootPosition = Eigen::Vector3d::Zero();
  Eigen::Matrix3d rootRotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d rootVelocity = Eigen::Vector3d::Zero(), rootAngularVelocity = Eigen::Vector3d::Zero();
  std::vector<double> angles, rates;  // one per DOF, World::jointAngles' convention
};

// Character c's pose now (its root bone and its joints as the world observes them).
CharacterPose currentPose(const World& world, int c);

// Puts character c in the pose: each child bone placed from its parent through its
// joint's rotation (hinge: about its axis; ball: the intrinsic Euler angles of
// joint_angles.h), the joint's anchor shared, velocities those of the rigid chain
// moving with the root and the joint rates. Other characters and the targets are left
// as they are. Throws std::invalid_argument on wrong sizes or a universal joint.
void setPose(World& world, int c, const CharacterPose& pose);

}  // namespace sparring
