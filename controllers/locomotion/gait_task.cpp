#include "controllers/locomotion/gait_task.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace sparring {

GaitTask::GaitTask(const World& world, int character, GaitGoal goal) : character_(character), goal_(goal) {
  const CharacterDef& def = world.character(character);
  if (def.effectors.empty())
    throw std::invalid_argument("character '" + def.name + "' (" + def.sourceFile +
                                ") has no end effectors; gait optimization needs them (the 'effectors' list)");
  if (!def.locomotion.present)
    throw std::invalid_argument("character '" + def.name + "' (" + def.sourceFile +
                                ") has no 'locomotion' block (feet, fall bones, angle tolerances)");
  goal_.direction.z() = 0;
  if (goal_.direction.norm() < 1e-9) throw std::invalid_argument("GaitGoal: the walking direction must be horizontal");
  goal_.direction.normalize();
  const double yaw = std::atan2(goal_.direction.y(), goal_.direction.x());
  walkFrame_ = Eigen::Quaterniond(Eigen::AngleAxisd(-yaw, Eigen::Vector3d::UnitZ()));
  const Eigen::Quaterniond toDirection(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  // The rest pose (character frame, facing +x) turned to face the walking direction.
  for (const BoneDef& b : def.bones) restRotation_.push_back(toDirection * b.rotation);
  tolerance_ = def.locomotion.angleTolerance;
  feet_ = def.locomotion.feet;
  fallBone_.assign(def.bones.size(), 0);
  for (int b : def.locomotion.fallBones) fallBone_[b] = 1;
  stateSize_ = 1 + 4 + 3 * static_cast<int>(def.bones.size()) + world.dofCount(character) + 1;
}

GaitTask::StepCost GaitTask::stepCost(const World& w) const {
  StepCost c;
  const int n = static_cast<int>(restRotation_.size());
  for (int b = 0; b < n; ++b) {
    const Eigen::Quaterniond q(w.boneRotation(character_, b));
    const double angle = q.angularDistance(restRotation_[b]);
    c.pose += std::pow(angle / tolerance_[b], 2);
  }
  Eigen::Vector3d feet(0, 0, -1e9);
  Eigen::Vector2d xy(0, 0);
  for (int e : feet_) {
    const Eigen::Vector3d p = w.effectorPosition(character_, e);
    xy += p.head<2>();
    feet.z() = std::max(feet.z(), p.z());
  }
  xy /= static_cast<double>(feet_.size());
  feet.x() = xy.x(), feet.y() = xy.y();
  Eigen::Vector3d off = w.centerOfMass(character_) - feet;
  if (off.z() > 0) off.z() = 0;
  c.balance = off.squaredNorm() / std::pow(goal_.balanceTolerance, 2);
  Eigen::Vector3d dv = w.centerOfMassVelocity(character_) - goal_.speed * goal_.direction;
  if (dv.z() > 0) dv.z() = 0;
  c.velocity = dv.squaredNorm() / std::pow(goal_.velocityTolerance, 2);
  const int joints = static_cast<int>(w.character(character_).joints.size());
  for (int j = 0; j < joints; ++j) c.torque += w.jointTorque(character_, j).squaredNorm();
  c.torque /= goal_.torqueScale * goal_.torqueScale;
  return c;
}

bool GaitTask::fallen(const World& w) const {
  for (const Contact& k : w.contacts()) {
    if (!k.b.isGround()) continue;
    if (k.a.character == character_ && fallBone_[k.a.bone]) return true;
  }
  return false;
}

bool GaitTask::broken(const Eigen::Vector3d& comBefore, const World& w) const {
  const Eigen::Vector3d com = w.centerOfMass(character_);
  return !com.allFinite() || (com - comBefore).norm() > goal_.brokenJump;
}

void GaitTask::state(const World& w, std::span<double> out) const {
  const CharacterDef& def = w.character(character_);
  const int root = def.rootBone;
  size_t k = 0;
  out[k++] = w.bonePosition(character_, root).z();
  Eigen::Quaterniond q = walkFrame_ * Eigen::Quaterniond(w.boneRotation(character_, root));
  if (q.w() < 0) q.coeffs() = -q.coeffs();  // one sign for one rotation
  out[k++] = q.w(), out[k++] = q.x(), out[k++] = q.y(), out[k++] = q.z();
  for (int b = 0; b < static_cast<int>(def.bones.size()); ++b) {
    const Eigen::Vector3d omega = walkFrame_ * w.boneAngularVelocity(character_, b);
    out[k++] = omega.x(), out[k++] = omega.y(), out[k++] = omega.z();
  }
  const int dofs = w.dofCount(character_);
  w.jointAngles(character_, out.subspan(k, dofs), {});
  k += dofs;
  out[k++] = 0;  // the spare slot: 0 for the planner (part 2 puts the cycle phase here)
}

double GaitTask::forwardSpeed(const World& w) const { return w.centerOfMassVelocity(character_).dot(goal_.direction); }
double GaitTask::forwardPosition(const World& w) const { return w.centerOfMass(character_).dot(goal_.direction); }

}  // namespace sparring
