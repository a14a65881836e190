#include "controllers/hits.h"

#include <algorithm>

namespace sparring {

namespace {
constexpr int kNone = 0, kHand = 1, kHead = 2, kTorso = 3;
}

HitClassifier::HitClassifier(const World& world, const DamageRule& rule) : rule_(rule) {
  for (int c = 0; c < world.characterCount(); ++c) {
    const CharacterDef& cd = world.character(c);
    std::vector<int> roles(cd.bones.size(), kNone);
    auto mark = [&](const std::vector<std::string>& names, int role) {
      for (const auto& n : names)
        if (int b = cd.boneIndex(n); b >= 0) roles[b] = role;
    };
    mark(rule.hands, kHand);
    mark(rule.head, kHead);
    mark(rule.torso, kTorso);
    boneRole_.push_back(std::move(roles));
  }
}

bool HitClassifier::isHandBone(int character, int bone) const { return boneRole_[character][bone] == kHand; }

std::optional<Hit> HitClassifier::classify(const World& world, const Contact& c) const {
  if (c.b.isGround() || c.a.character == c.b.character) return std::nullopt;
  const int roleA = boneRole_[c.a.character][c.a.bone], roleB = boneRole_[c.b.character][c.b.bone];
  const bool aHits = roleA == kHand && (roleB == kHead || roleB == kTorso);
  const bool bHits = roleB == kHand && (roleA == kHead || roleA == kTorso);
  if (!aHits && !bHits) return std::nullopt;
  Hit h;
  const ContactSide& hand = aHits ? c.a : c.b;
  const ContactSide& target = aHits ? c.b : c.a;
  h.attacker = hand.character;
  h.defender = target.character;
  h.handBone = hand.bone;
  h.defenderBone = target.bone;
  h.region = boneRole_[target.character][target.bone] == kHead ? HitRegion::Head : HitRegion::Torso;
  h.momentum = world.character(hand.character).bones[hand.bone].mass * c.approachSpeed;
  h.position = c.position;
  return h;
}

}  // namespace sparring
