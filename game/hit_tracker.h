#pragma once
// Turns per-step contact reports into punches: the first damaging hand-on-target
// contact counts; the same hand scores again only after a moment without damaging
// contacts (one punch touches for several steps). Light touches never count and never
// block a later punch, as in the planner's CostPunch.
#include <vector>

#include "controllers/hits.h"

namespace sparring {

class HitTracker {
 public:
  HitTracker(const World& world, const DamageRule& rule, double rearmSeconds = 0.25);
  // Call after every physics step; returns the punches that landed in it.
  const std::vector<Hit>& update(const World& world);
  int count(int attacker) const { return counts_[attacker]; }
  void reset();  // forget counts and recent punches (after the world is rewound)

 private:
  HitClassifier classifier_;
  double rearm_;
  std::vector<double> lastTouch_;  // per (character, bone): time of the last damaging contact
  std::vector<int> counts_;
  std::vector<Hit> landed_;
  int bonesPerCharacter_;
};

}  // namespace sparring
