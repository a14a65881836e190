#include "engine/pose.h"

#include <Eigen/Geometry>
#include <stdexcept>

#include "engine/joint_angles.h"

namespace sparring {

CharacterPose currentPose(const World& world, int c) {
  const CharacterDef& def = world.character(c);
  CharacterPose p;
  p.rootPosition = world.bonePosition(c, def.rootBone);
  p.rootRotation = world.boneRotation(c, def.rootBone);
  p.rootVelocity = world.boneLinearVelocity(c, def.rootBone);
  p.rootAngularVelocity = world.boneAngularVelocity(c, def.rootBone);
  p.angles.resize(world.dofCount(c));
  p.rates.resize(world.dofCount(c));
  world.jointAngles(c, p.angles, p.rates);
  return p;
}

namespace {
Eigen::Matrix3d axisRotation(int axis, double angle) {
  return Eigen::AngleAxisd(angle, Eigen::Vector3d::Unit(axis)).toRotationMatrix();
}
}  // namespace

void setPose(World& world, int c, const CharacterPose& pose) {
  const CharacterDef& def = world.character(c);
  const int bones = static_cast<int>(def.bones.size()), dofs = world.dofCount(c);
  if (static_cast<int>(pose.angles.size()) != dofs || static_cast<int>(pose.rates.size()) != dofs)
    throw std::invalid_argument("setPose: " + std::to_string(dofs) + " joint angles and rates expected");
  std::vector<Eigen::Matrix3d> R(bones), rest(bones);
  std::vector<Eigen::Vector3d> p(bones), v(bones), w(bones);
  std::vector<char> placed(bones, 0);
  for (int b = 0; b < bones; ++b) rest[b] = def.bones[b].rotation.toRotationMatrix();
  const int root = def.rootBone;
  R[root] = pose.rootRotation, p[root] = pose.rootPosition, v[root] = pose.rootVelocity, w[root] = pose.rootAngularVelocity;
  placed[root] = 1;
  std::vector<int> firstDof(def.joints.size());
  for (size_t j = 0, d = 0; j < def.joints.size(); d += def.joints[j].dofs.size(), ++j) firstDof[j] = static_cast<int>(d);
  // Parents before children, whatever order the file lists the joints in.
  for (bool progress = true; progress;) {
    progress = false;
    for (size_t j = 0; j < def.joints.size(); ++j) {
      const JointDef& jd = def.joints[j];
      const int a = jd.parent, b = jd.child, d = firstDof[j];
      if (!placed[a] || placed[b]) continue;
      // Character-frame (rest) directions to the world, as the parent has turned.
      const Eigen::Matrix3d frame = R[a] * rest[a].transpose();
      Eigen::Matrix3d q = Eigen::Matrix3d::Identity();  // the joint's rotation, character frame
      Eigen::Vector3d relative = Eigen::Vector3d::Zero();  // the child's angular velocity on the parent's
      Eigen::Matrix3d E;                                   // ball: the joint's axes, character frame
      switch (jd.type) {
        case JointType::Fixed: break;
        case JointType::Hinge: {
          const Eigen::Vector3d axis = jd.axes.at(0).normalized();
          q = Eigen::AngleAxisd(pose.angles[d], axis).toRotationMatrix();
          relative = pose.rates[d] * (frame * axis);
          break;
        }
        case JointType::Ball:
          for (int i = 0; i < 3; ++i) E.col(i) = jd.axes.at(i).normalized();
          q = E * axisRotation(0, pose.angles[d]) * axisRotation(1, pose.angles[d + 1]) * axisRotation(2, pose.angles[d + 2]) *
              E.transpose();
          break;
        case JointType::Universal:
          throw std::invalid_argument("setPose: universal joint '" + jd.name + "' is not supported");
      }
      R[b] = frame * q * rest[b];
      const Eigen::Vector3d anchor = p[a] + frame * (jd.anchor - def.bones[a].position);
      p[b] = anchor + frame * q * (def.bones[b].position - jd.anchor);
      if (jd.type == JointType::Ball) {  // the Euler rates about the axes the world observes them on
        const BallJointAngles now = ballJointAngles(R[a], R[b], rest[a].transpose() * E, rest[a].transpose() * rest[b]);
        for (int i = 0; i < 3; ++i) relative += pose.rates[d + i] * now.axis[i];
      }
      w[b] = w[a] + relative;
      v[b] = v[a] + w[a].cross(anchor - p[a]) + w[b].cross(p[b] - anchor);
      placed[b] = 1;
      progress = true;
    }
  }
  WorldState s = world.capture();
  int first = 0;
  for (int k = 0; k < c; ++k) first += static_cast<int>(world.character(k).bones.size());
  for (int b = 0; b < bones; ++b) {
    if (!placed[b]) throw std::invalid_argument("setPose: bone '" + def.bones[b].name + "' is not connected to the root");
    BodyState& body = s.bodies[first + b];
    const Eigen::Quaterniond quat(R[b]);
    const double qs[4] = {quat.w(), quat.x(), quat.y(), quat.z()};
    for (int i = 0; i < 4; ++i) body.quaternion[i] = qs[i];
    const Eigen::Matrix3d Rn = quat.normalized().toRotationMatrix();
    for (int i = 0; i < 3; ++i) {
      for (int k = 0; k < 3; ++k) body.rotation[4 * i + k] = Rn(i, k);
      body.rotation[4 * i + 3] = 0;
      body.position[i] = p[b][i];
      body.linearVelocity[i] = v[b][i];
      body.angularVelocity[i] = w[b][i];
    }
  }
  world.restore(s);
}

}  // namespace sparring
