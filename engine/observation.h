#pragma once
// A character's observable state in one struct, in the world frame and in the
// character frame (origin at the root bone, x forward along the root's heading,
// z up), for controllers, costs and learning.
#include <Eigen/Core>
#include <vector>

#include "engine/world.h"

namespace sparring {

struct CharacterObservation {
  std::vector<double> angles, angleRates;                  // per DOF
  std::vector<Eigen::Vector3d> bonePositions, boneVelocities;          // world
  std::vector<Eigen::Vector3d> effectorPositions, effectorVelocities;  // world
  std::vector<Eigen::Vector3d> localBonePositions, localEffectorPositions;  // character frame
  Eigen::Vector3d centerOfMass{0, 0, 0}, centerOfMassVelocity{0, 0, 0};
  Eigen::Vector3d frameOrigin{0, 0, 0};
  double heading = 0;  // radians about +z
};

// Fills out, reusing its storage.
void observeCharacter(const World& world, int character, CharacterObservation& out);

}  // namespace sparring
