#pragma once
// What counts as a damaging punch, shared by the controller's CostPunch and the match
// rules so that the planner aims for exactly what scores: a contact between an
// attacker's hand and the defender's head or torso whose hand momentum (hand mass x
// approach speed along the contact normal) reaches the threshold.
#include <optional>
#include <string>
#include <vector>

#include "engine/contact.h"
#include "engine/world.h"

namespace sparring {

enum class HitRegion { Head, Torso };

struct DamageRule {
  double minMomentum = 1.2;          // kg m/s
  std::vector<std::string> hands{"hand_l", "hand_r"};
  std::vector<std::string> head{"head"};
  std::vector<std::string> torso{"torso"};
};

struct Hit {
  int attacker = -1, defender = -1;
  int handBone = -1;
  int defenderBone = -1;             // the bone of the defender that was struck
  HitRegion region = HitRegion::Torso;
  double momentum = 0;
  Eigen::Vector3d position{0, 0, 0};
};

// Bone-index lookups for one scene, resolved once.
class HitClassifier {
 public:
  HitClassifier(const World& world, const DamageRule& rule);
  // A hit if the contact is hand-on-head/torso between two characters (any momentum).
  std::optional<Hit> classify(const World& world, const Contact& c) const;
  double minMomentum() const { return rule_.minMomentum; }
  bool isHandBone(int character, int bone) const;

 private:
  DamageRule rule_;
  std::vector<std::vector<int>> boneRole_;  // per character, per bone: 0 none, 1 hand, 2 head, 3 torso
};

}  // namespace sparring
