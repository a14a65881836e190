#include "game/hit_tracker.h"

#include <algorithm>
#include <limits>

namespace sparring {

HitTracker::HitTracker(const World& world, const DamageRule& rule, double rearmSeconds)
    : classifier_(world, rule), rearm_(rearmSeconds), counts_(world.characterCount(), 0) {
  bonesPerCharacter_ = 0;
  for (int c = 0; c < world.characterCount(); ++c)
    bonesPerCharacter_ = std::max(bonesPerCharacter_, static_cast<int>(world.character(c).bones.size()));
  lastTouch_.assign(world.characterCount() * bonesPerCharacter_, -std::numeric_limits<double>::infinity());
}

void HitTracker::reset() {
  std::fill(lastTouch_.begin(), lastTouch_.end(), -std::numeric_limits<double>::infinity());
  std::fill(counts_.begin(), counts_.end(), 0);
}

const std::vector<Hit>& HitTracker::update(const World& world) {
  landed_.clear();
  const double now = world.time();
  for (const Contact& c : world.contacts()) {
    auto h = classifier_.classify(world, c);
    if (!h || h->momentum < classifier_.minMomentum()) continue;
    // A punch keeps delivering damaging contacts for a few steps: count the first.
    double& last = lastTouch_[h->attacker * bonesPerCharacter_ + h->handBone];
    const bool armed = now - last > rearm_;
    last = now;
    if (armed) {
      landed_.push_back(*h);
      ++counts_[h->attacker];
    }
  }
  return landed_;
}

}  // namespace sparring
