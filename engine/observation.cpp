#include "engine/observation.h"

#include <Eigen/Geometry>
#include <cmath>

namespace sparring {

void observeCharacter(const World& world, int c, CharacterObservation& out) {
  const CharacterDef& cd = world.character(c);
  const int dofs = world.dofCount(c);
  out.angles.resize(dofs);
  out.angleRates.resize(dofs);
  world.jointAngles(c, out.angles, out.angleRates);

  const size_t bones = cd.bones.size(), effectors = cd.effectors.size();
  out.bonePositions.resize(bones);
  out.boneVelocities.resize(bones);
  out.localBonePositions.resize(bones);
  out.effectorPositions.resize(effectors);
  out.effectorVelocities.resize(effectors);
  out.localEffectorPositions.resize(effectors);

  // Heading: the root's rest-pose forward (+x of the placement) as it points now.
  const double placementYaw = world.def().characters[c].yaw;
  const Eigen::Matrix3d rootNow = world.boneRotation(c, cd.rootBone);
  const Eigen::Matrix3d rootRest = (Eigen::AngleAxisd(placementYaw, Eigen::Vector3d::UnitZ()) *
                                    cd.bones[cd.rootBone].rotation).toRotationMatrix();
  const Eigen::Vector3d forward = rootNow * rootRest.transpose() *
                                  Eigen::Vector3d(std::cos(placementYaw), std::sin(placementYaw), 0);
  out.heading = std::atan2(forward.y(), forward.x());
  out.frameOrigin = world.bonePosition(c, cd.rootBone);
  const Eigen::Matrix3d toLocal = Eigen::AngleAxisd(-out.heading, Eigen::Vector3d::UnitZ()).toRotationMatrix();

  for (size_t b = 0; b < bones; ++b) {
    out.bonePositions[b] = world.bonePosition(c, static_cast<int>(b));
    out.boneVelocities[b] = world.boneLinearVelocity(c, static_cast<int>(b));
    out.localBonePositions[b] = toLocal * (out.bonePositions[b] - out.frameOrigin);
  }
  for (size_t e = 0; e < effectors; ++e) {
    out.effectorPositions[e] = world.effectorPosition(c, static_cast<int>(e));
    out.effectorVelocities[e] = world.effectorVelocity(c, static_cast<int>(e));
    out.localEffectorPositions[e] = toLocal * (out.effectorPositions[e] - out.frameOrigin);
  }
  out.centerOfMass = world.centerOfMass(c);
  out.centerOfMassVelocity = world.centerOfMassVelocity(c);
}

}  // namespace sparring
