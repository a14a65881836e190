#include "game/match_rules.h"

#include <algorithm>

#include "controllers/boxer_settings.h"
#include "engine/json_fields.h"

namespace sparring {

MatchRules loadMatchRules(const std::string& path) {
  nlohmann::json json = JsonField::parseDocument(JsonField::readFile(path), path);
  JsonField doc(json, path, "");
  doc.requireFormat("sparring-match-rules");
  doc.allowOnlyKeys({"format", "version", "description", "damage", "match"});
  MatchRules r;
  r.damage = loadDamageRule(path);
  auto d = doc["damage"];
  r.damagePerMomentum = d.positiveNumber("damage_per_momentum", r.damagePerMomentum);
  r.headMultiplier = d.positiveNumber("head_multiplier", r.headMultiplier);
  auto m = doc["match"];
  m.allowOnlyKeys({"health", "rounds", "round_seconds", "tick_hz"});
  r.health = m["health"].positiveNumber();
  r.rounds = m["rounds"].integer();
  if (r.rounds < 1 || r.rounds > 99) m["rounds"].fail("must be between 1 and 99");
  r.roundSeconds = m["round_seconds"].positiveNumber();
  if (r.roundSeconds < 5 || r.roundSeconds > 3600) m["round_seconds"].fail("must be between 5 and 3600 seconds");
  r.tickHz = m.integer("tick_hz", r.tickHz);
  if (r.tickHz < 5 || r.tickHz > 240) m["tick_hz"].fail("must be a whole number of ticks per second, 5 to 240");
  return r;
}

const char* outcomeName(MatchOutcome o) {
  switch (o) {
    case MatchOutcome::Running: return "running";
    case MatchOutcome::KnockOut: return "knock-out";
    case MatchOutcome::Points: return "points";
    case MatchOutcome::Draw: return "draw";
  }
  return "?";
}

Referee::Referee(const MatchRules& rules) : rules_(rules) { rematch(); }

void Referee::rematch() {
  health_[0] = health_[1] = rules_.health;
  landed_[0] = landed_[1] = 0;
  round_ = 1;
  roundLeft_ = rules_.roundSeconds;
  outcome_ = MatchOutcome::Running;
  winner_ = -1;
}

void Referee::restore(const double health[2], const int landed[2], int round, double roundTimeLeft, MatchOutcome outcome, int winner) {
  for (int i = 0; i < 2; ++i) health_[i] = health[i], landed_[i] = landed[i];
  round_ = round, roundLeft_ = roundTimeLeft, outcome_ = outcome, winner_ = winner;
}

double Referee::onHit(const Hit& hit) {
  if (over() || hit.attacker < 0 || hit.attacker > 1 || hit.defender != 1 - hit.attacker) return 0;
  if (hit.momentum < rules_.damage.minMomentum) return 0;
  const double damage =
      rules_.damagePerMomentum * hit.momentum * (hit.region == HitRegion::Head ? rules_.headMultiplier : 1.0);
  health_[hit.defender] = std::max(0.0, health_[hit.defender] - damage);
  ++landed_[hit.attacker];
  if (health_[hit.defender] <= 0) {
    outcome_ = MatchOutcome::KnockOut;
    winner_ = hit.attacker;
  }
  return damage;
}

void Referee::advance(double dt) {
  if (over() || dt <= 0) return;
  roundLeft_ -= dt;
  if (roundLeft_ > 1e-9) return;  // n ticks of 1/30 s leave rounding dust on the clock
  if (round_ < rules_.rounds) {
    ++round_;
    roundLeft_ = rules_.roundSeconds;
  } else {
    roundLeft_ = 0;
    finishOnPoints();
  }
}

void Referee::finishOnPoints() {
  if (health_[0] == health_[1]) {
    outcome_ = MatchOutcome::Draw;
    winner_ = -1;
  } else {
    outcome_ = MatchOutcome::Points;
    winner_ = health_[0] > health_[1] ? 0 : 1;
  }
}

}  // namespace sparring
