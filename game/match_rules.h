#pragma once
// The rules of a match, shared by practice matches, the server and the client:
// health per boxer, damage from punches (momentum above the threshold, head counts
// more), rounds with a timer, knock-out, a winner, rematch. Time is passed in.
#include <string>

#include "controllers/hits.h"
#include "controllers/tick_clock.h"

namespace sparring {

struct MatchRules {
  DamageRule damage;
  double damagePerMomentum = 4.0;  // health points per kg m/s of hand momentum
  double headMultiplier = 2.0;
  double health = 100;
  int rounds = 3;
  double roundSeconds = 60;
  // Control ticks per simulated second: the match's one clock. Boxers plan once a
  // tick, the server sends a snapshot a tick, and Welcome tells clients this rate.
  int tickHz = kDefaultTickHz;
};

// From assets/rules/match.json; throws AssetError naming the file and field.
MatchRules loadMatchRules(const std::string& path);

enum class MatchOutcome { Running, KnockOut, Points, Draw };

class Referee {
 public:
  explicit Referee(const MatchRules& rules);

  // A landed punch; returns the damage it did (0 once the match is over).
  double onHit(const Hit& hit);
  // Advance the round clock by dt seconds of simulated time.
  void advance(double dt);
  void rematch();
  // Continue a match from its score and clock (a replay's keyframe).
  void restore(const double health[2], const int landed[2], int round, double roundTimeLeft, MatchOutcome outcome, int winner);

  const MatchRules& rules() const { return rules_; }
  double health(int boxer) const { return health_[boxer]; }
  int round() const { return round_; }                // 1-based
  double roundTimeLeft() const { return roundLeft_; }
  bool over() const { return outcome_ != MatchOutcome::Running; }
  MatchOutcome outcome() const { return outcome_; }
  int winner() const { return winner_; }              // -1: none (running or draw)
  int punchesLanded(int boxer) const { return landed_[boxer]; }

 private:
  void finishOnPoints();

  MatchRules rules_;
  double health_[2];
  int landed_[2];
  int round_ = 1;
  double roundLeft_;
  MatchOutcome outcome_ = MatchOutcome::Running;
  int winner_ = -1;
};

const char* outcomeName(MatchOutcome o);

}  // namespace sparring
