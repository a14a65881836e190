#include "game/ai_commander.h"

#include <algorithm>
#include <cmath>

namespace sparring {

AiCommander::AiCommander(int self, uint64_t seed, double difficulty)
    : self_(self), opponent_(1 - self), difficulty_(std::clamp(difficulty, 0.0, 1.0)), rng_(seed) {}

bool AiCommander::threatened(const World& world) const {
  const CharacterDef& me = world.character(self_);
  const int head = me.boneIndex("head");
  const Eigen::Vector3d headPos = world.bonePosition(self_, head);
  const CharacterDef& them = world.character(opponent_);
  for (const char* hand : {"hand_l", "hand_r"}) {
    const int e = them.effectorIndex(hand);
    if (e < 0) continue;
    const Eigen::Vector3d toHead = headPos - world.effectorPosition(opponent_, e);
    const double closing = world.effectorVelocity(opponent_, e).dot(toHead.normalized());
    if (toHead.norm() < 0.8 && closing > 1.5) return true;  // a punch starts ~0.6 m from the head
  }
  return false;
}

BoxerCommand AiCommander::decide(const World& world, double dt) {
  std::uniform_real_distribution<double> u(0, 1);
  commandAge_ += dt;
  cooldown_ -= dt;
  reaction_ -= dt;
  if (reaction_ > 0) return command_;
  // Slower players look at the scene less often.
  reaction_ = (0.3 - 0.2 * difficulty_) * (0.5 + u(rng_));

  auto set = [&](const BoxerCommand& c) {
    if (c.type != command_.type || c.hand != command_.hand || c.targetBone != command_.targetBone) commandAge_ = 0;
    command_ = c;
  };
  if (threatened(world) && u(rng_) < 0.2 + 0.7 * difficulty_) {
    set(BoxerCommand::guard());
    return command_;
  }
  if (command_.type == CommandType::Punch && commandAge_ < 0.7) return command_;  // let the punch finish
  if (command_.type == CommandType::Guard && commandAge_ < 0.4) return command_;

  const CharacterDef& them = world.character(opponent_);
  const int head = them.boneIndex("head"), torso = them.boneIndex("torso");
  const Eigen::Vector3d myShoulder = world.bonePosition(self_, world.character(self_).boneIndex("torso"));
  const double distance = (world.bonePosition(opponent_, head) - myShoulder).norm();
  if (cooldown_ <= 0 && distance < 1.1 && u(rng_) < 0.4 + 0.5 * difficulty_) {
    const int hand = u(rng_) < 0.5 ? 0 : 1;
    const bool toHead = u(rng_) < 0.6;
    // Less accurate aim at lower difficulty: an offset on the target bone.
    std::normal_distribution<double> aim(0.0, 0.06 * (1 - difficulty_));
    set(BoxerCommand::punch(hand, toHead ? head : torso, {aim(rng_), aim(rng_), aim(rng_)}));
    cooldown_ = 0.9 + (1 - difficulty_) * 1.0 * u(rng_);
    return command_;
  }
  set(BoxerCommand::ready());
  return command_;
}

}  // namespace sparring
