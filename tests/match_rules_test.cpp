// Match rules: damage, knock-out, rounds, points, rematch, and broken rule files.
#include <catch2/catch.hpp>
#include <fstream>
#include <nlohmann/json.hpp>

#include "engine/asset_error.h"
#include "engine/json_fields.h"
#include "engine/scene_def.h"
#include "game/match_rules.h"

using namespace sparring;

namespace {
Hit punch(int attacker, double momentum, HitRegion region) {
  Hit h;
  h.attacker = attacker;
  h.defender = 1 - attacker;
  h.momentum = momentum;
  h.region = region;
  return h;
}
}  // namespace

TEST_CASE("the shipped rules load", "[match]") {
  MatchRules r = loadMatchRules(assetPath("rules/match.json"));
  CHECK(r.health == 100);
  CHECK(r.rounds == 3);
  CHECK(r.roundSeconds == 60);
  CHECK(r.damage.minMomentum == Approx(1.2));
  CHECK(r.headMultiplier == 2);
}

TEST_CASE("punches above the threshold do damage, the head counts more", "[match]") {
  MatchRules r;
  Match m(r);
  CHECK(m.onHit(punch(0, 1.0, HitRegion::Head)) == 0);  // below the threshold
  CHECK(m.onHit(punch(0, 2.0, HitRegion::Torso)) == Approx(8.0));
  CHECK(m.onHit(punch(0, 2.0, HitRegion::Head)) == Approx(16.0));
  CHECK(m.health(1) == Approx(76));
  CHECK(m.health(0) == 100);
  CHECK(m.punchesLanded(0) == 2);
  Hit self = punch(0, 5, HitRegion::Head);
  self.defender = 0;
  CHECK(m.onHit(self) == 0);  // malformed: no self-damage
}

TEST_CASE("a knock-out ends the match with a winner", "[match]") {
  Match m(MatchRules{});
  while (!m.over()) m.onHit(punch(1, 3.0, HitRegion::Head));
  CHECK(m.outcome() == MatchOutcome::KnockOut);
  CHECK(m.winner() == 1);
  CHECK(m.health(0) == 0);
  CHECK(m.onHit(punch(1, 3.0, HitRegion::Head)) == 0);  // nothing after the end
  m.rematch();
  CHECK_FALSE(m.over());
  CHECK(m.health(0) == 100);
  CHECK(m.round() == 1);
}

TEST_CASE("rounds run on the clock and the match ends on points", "[match]") {
  MatchRules r;
  r.rounds = 2;
  r.roundSeconds = 10;
  Match m(r);
  m.onHit(punch(0, 2.0, HitRegion::Torso));
  for (int i = 0; i < 299; ++i) m.advance(1.0 / 30);
  CHECK(m.round() == 1);
  m.advance(1.0 / 30);
  m.advance(1.0 / 30);
  CHECK(m.round() == 2);
  for (int i = 0; i < 400; ++i) m.advance(1.0 / 30);
  CHECK(m.over());
  CHECK(m.outcome() == MatchOutcome::Points);
  CHECK(m.winner() == 0);
  Match even(r);
  for (int i = 0; i < 700; ++i) even.advance(1.0 / 30);
  CHECK(even.outcome() == MatchOutcome::Draw);
}

TEST_CASE("broken rule files name the field", "[match]") {
  auto doc = nlohmann::json::parse(JsonField::readFile(assetPath("rules/match.json")));
  const std::string path = "/tmp/sparring-test-rules.json";
  auto expectError = [&](const nlohmann::json& d, const std::string& text) {
    std::ofstream(path) << d.dump();
    CHECK_THROWS_WITH(loadMatchRules(path), Catch::Contains(text));
  };
  auto d = doc;
  d["match"]["rounds"] = 0;
  expectError(d, "match.rounds: must be between 1 and 99");
  d = doc;
  d["damage"]["min_momentum"] = -1;
  expectError(d, "damage.min_momentum: must be positive");
  d = doc;
  d["match"].erase("health");
  expectError(d, "match.health: missing required field");
}
