// Match rules: damage, knock-out, rounds, points, rematch, and broken rule files.
#include <catch2/catch.hpp>
#include <fstream>
#include <nlohmann/json.hpp>

#include "engine/asset_error.h"
#include "engine/json_fields.h"
#include "engine/scene_def.h"
#include "engine/character_def.h"
#include "engine/world.h"
#include "game/hit_tracker.h"
#include "game/match_rules.h"
#include "test_files.h"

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
  Referee m(r);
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
  Referee m(MatchRules{});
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
  Referee m(r);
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
  Referee even(r);
  for (int i = 0; i < 700; ++i) even.advance(1.0 / 30);
  CHECK(even.outcome() == MatchOutcome::Draw);
}

TEST_CASE("broken rule files name the field", "[match]") {
  auto doc = nlohmann::json::parse(JsonField::readFile(assetPath("rules/match.json")));
  const test::TempDir dir;
  const std::string path = dir.file("sparring-test-rules.json");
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

namespace {
// A bare target: red is one anchored sphere named "head", blue one free sphere named
// "hand_l" of 1 kg, in the air with no gravity, so a throw is a clean punch.
struct PunchBag {
  World w;
  HitTracker hits;
  static CharacterDef ball(const char* bone, bool anchored, double mass) {
    nlohmann::json j = {{"format", "sparring-character"}, {"version", 1}, {"name", bone},
                        {"root", {{"bone", bone}, {"anchored", anchored}}},
                        {"bones", {{{"name", bone}, {"shape", {{"type", "sphere"}, {"radius", 0.1}}},
                                    {"mass", mass}, {"position", {0, 0, 0}}}}},
                        {"joints", nlohmann::json::array()}};
    return parseCharacter(j.dump(), std::string(bone) + " (test)");
  }
  static SceneDef scene() {
    SceneDef s;
    s.sourceFile = "(punch bag)";
    s.gravity = Eigen::Vector3d::Zero();
    s.ground = false;
    s.characters.push_back({"red", ball("head", true, 5), {0, 0, 1.5}, 0});
    s.characters.push_back({"blue", ball("hand_l", false, 1), {0.5, 0, 1.5}, 0});
    return s;
  }
  explicit PunchBag(double rearmSeconds) : w(scene()), hits(w, DamageRule{}, rearmSeconds) {}
  // The hand driven from 0.5 m in front at `speed` m/s for 0.2 s (1 kg: momentum =
  // speed; it keeps pressing into the head for several steps, as an arm does), then
  // free for the rest of `seconds`; returns how many punches were counted meanwhile.
  int throwAt(double speed, double seconds) {
    WorldState s = w.capture();
    // Back to the start position, keeping the clock (the state's step count).
    const WorldState start = startState();
    s.bodies = start.bodies;
    w.restore(s);
    int counted = 0;
    for (int k = 0; k < static_cast<int>(std::lround(seconds / w.timestep())); ++k) {
      if (k * w.timestep() < 0.2) dBodySetLinearVel(w.odeBody(1, 0), -speed, 0, 0);
      w.step();
      for (const Hit& h : hits.update(w)) {
        CHECK(h.attacker == 1);
        CHECK(h.region == HitRegion::Head);
        ++counted;
      }
    }
    return counted;
  }
  WorldState startState() const {
    static const WorldState s = World(scene()).capture();
    return s;
  }
};
}  // namespace

TEST_CASE("a punch counts once, the hand re-arms after its interval, light touches never count", "[match][hits]") {
  PunchBag bag(0.25);
  // A 3 m/s throw (3 kg m/s, over the 1.2 threshold) touches for several steps, counts once.
  CHECK(bag.throwAt(3.0, 0.5) == 1);
  CHECK(bag.hits.count(1) == 1);
  CHECK(bag.hits.count(0) == 0);
  // After more than the interval, the same hand scores again.
  CHECK(bag.throwAt(3.0, 0.5) == 1);
  CHECK(bag.hits.count(1) == 2);
  // Light touches (0.5 kg m/s) never count, however many.
  CHECK(bag.throwAt(0.5, 1.0) == 0);
  CHECK(bag.throwAt(0.5, 1.0) == 0);
  CHECK(bag.hits.count(1) == 2);
  // ... and they do not block a real punch that follows at once.
  CHECK(bag.throwAt(3.0, 0.5) == 1);
}

TEST_CASE("within the re-arm interval of its last damaging touch a hand does not score again", "[match][hits]") {
  PunchBag bag(10.0);  // longer than the test
  CHECK(bag.throwAt(3.0, 0.5) == 1);
  CHECK(bag.throwAt(3.0, 0.5) == 0);
  CHECK(bag.throwAt(3.0, 0.5) == 0);
  bag.hits.reset();  // after a rewind: the touches are forgotten
  CHECK(bag.throwAt(3.0, 0.5) == 1);
}
