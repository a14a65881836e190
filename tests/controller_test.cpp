// The boxer's model-predictive controller: action splines, seeding, costs,
// thread-count invariance, the AI commander and small runs of the bench scenarios.
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <random>

#include "controllers/boxer_controller.h"
#include "engine/asset_error.h"
#include "engine/json_fields.h"
#include "game/ai_commander.h"
#include "game/offline_match.h"
#include "game/scenarios.h"
#include "test_scenes.h"
#include "test_files.h"

using namespace sparring;

namespace {
// The shipped settings, with the shipped rules' tick rate and damage rule.
ControllerOptions boxerSettings() { return loadContent().controller; }

TargetPlan randomPlan(int dofs, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  TargetPlan p = holdPlan(std::vector<double>(dofs, 0.0), 6);
  for (auto& v : p.previous) v = u(rng);
  for (auto& v : p.origin) v = u(rng);
  for (int i = 0; i < p.knots.size(); ++i) p.knots[i] = u(rng);
  p.phase = 2;
  return p;
}
}  // namespace

TEST_CASE("plans pass through their knots and are clamped to the joint limits", "[controller][spline]") {
  TargetPlan p = randomPlan(3, 1);
  p.phase = 0;
  std::vector<double> lo(3, -10), hi(3, 10), out(3);
  for (int k = 1; k <= 3; ++k) {
    evaluatePlan(p, 6.0 * k, lo, hi, out);
    for (int d = 0; d < 3; ++d) CHECK(out[d] == Approx(p.knots[(k - 1) * 3 + d]));
  }
  evaluatePlan(p, 0, lo, hi, out);
  for (int d = 0; d < 3; ++d) CHECK(out[d] == Approx(p.origin[d]));  // continuous with what executes now
  evaluatePlan(p, 100, lo, hi, out);                                  // past the horizon: settles on the last knot
  for (int d = 0; d < 3; ++d) CHECK(out[d] == Approx(p.knots[6 + d]));
  // Clamped: a knot far above the limit never yields a target above it.
  p.knots[0] = 50;
  std::vector<double> tight(3, 0.5), tightLo(3, -0.5);
  for (double t = 0; t <= 18; t += 0.5) {
    evaluatePlan(p, t, tightLo, tight, out);
    for (double v : out) CHECK(std::abs(v) <= 0.5);
  }
}

TEST_CASE("shifting a plan by a tick keeps the curve bit for bit", "[controller][spline]") {
  TargetPlan p = randomPlan(5, 2);
  std::vector<double> lo(5, -10), hi(5, 10), a(5), b(5);
  TargetPlan shifted = p;
  for (int s = 1; s <= 14; ++s) {  // across two knot roll-overs
    shifted = shiftPlan(shifted);
    for (int k = 0; k <= 18 - s; ++k) {
      evaluatePlan(p, k + s, lo, hi, a);
      evaluatePlan(shifted, k, lo, hi, b);
      for (int d = 0; d < 5; ++d) REQUIRE(a[d] == b[d]);
    }
  }
  CHECK(shifted.phase == (2 + 14) % 6);
}

TEST_CASE("a tick never does worse than continuing the previous plan", "[controller]") {
  SceneDef scene = test::ringScene();
  World match(scene);
  ControllerOptions s = boxerSettings();
  s.evaluationsPerTick = 29;  // exactly two generations: 15 + 14
  BoxerController ctl(scene, 0, s, 1);
  ctl.setCommand(BoxerCommand::moveHand(0, {0.4, 0.2, 1.4}));
  for (int t = 0; t < 6; ++t) {
    // At tick 3 the target jumps: continuing the old plan is now poor, and the tick must
    // return a better candidate than that (the best it evaluated, not the first).
    if (t == 3) ctl.setCommand(BoxerCommand::moveHand(0, {0.45, -0.1, 1.2}));
    const WorldState now = match.capture();
    const TargetPlan continued = ctl.plan().empty() ? TargetPlan{} : shiftPlan(ctl.plan());
    auto action = ctl.tick(now, {});
    // evaluate() outside a tick has no commitment term: the task's cost is what compares.
    const double chosen = ctl.stats().bestTerms.task();
    CHECK(ctl.evaluate(now, {}, ctl.plan()).terms.task() == chosen);
    if (!continued.empty()) CHECK(ctl.stats().bestCost <= ctl.evaluate(now, {}, continued).cost());
    if (t == 3) CHECK(chosen < ctl.evaluate(now, {}, continued).cost());
    // 15 + 14 rollouts: the second generation's column 0 is the carried best, not re-simulated.
    CHECK(ctl.stats().evaluations == 29);
    CHECK(ctl.stats().generations == 2);
    match.setTargets(0, std::vector<double>(action.begin(), action.end()));
    match.step();
    match.step();
  }
}

TEST_CASE("the chosen plan's prediction is what the match then does", "[controller]") {
  SceneDef scene = test::ringScene();
  World match(scene);
  ControllerOptions s = boxerSettings();
  s.evaluationsPerTick = 30;
  BoxerController ctl(scene, 0, s, 2);
  ctl.setCommand(BoxerCommand::punch(1, scene.characters[1].def.boneIndex("head")));
  for (int t = 0; t < 8; ++t) {
    const WorldState now = match.capture();
    auto action = ctl.tick(now, {});
    std::vector<Eigen::Vector3d> path;
    ctl.evaluate(now, {}, ctl.plan(), 0, &path);
    match.setTargets(0, std::vector<double>(action.begin(), action.end()));
    match.step();
    match.step();
    REQUIRE((match.effectorPosition(0, 1) - path[0]).norm() == 0.0);
  }
}

TEST_CASE("cost terms respond to the command on hand-made states", "[controller][costs]") {
  SceneDef scene = test::ringScene();
  World w(scene);
  for (int i = 0; i < 30; ++i) w.step();  // settle in the ready stance
  const WorldState now = w.capture();
  ControllerOptions s = boxerSettings();
  BoxerController ctl(scene, 0, s, 1);
  const TargetPlan hold = holdPlan(w.targets(0), 6);
  const Eigen::Vector3d hand = w.effectorPosition(0, 0);

  ctl.setCommand(BoxerCommand::ready());
  const auto ready = ctl.evaluate(now, {}, hold);
  CHECK(ready.terms.move == 0);
  CHECK(ready.terms.punch == 0);
  CHECK(ready.terms.effort < 1e-20);  // holding: no target changes
  CHECK(ready.terms.pose < 0.05);  // already in the ready stance

  ctl.setCommand(BoxerCommand::moveHand(0, hand));
  const double near = ctl.evaluate(now, {}, hold).terms.move;
  ctl.setCommand(BoxerCommand::moveHand(0, hand + Eigen::Vector3d(0, 0, 0.3)));
  const double far = ctl.evaluate(now, {}, hold).terms.move;
  CHECK(far == Approx(18 * s.costs.move * 0.09).epsilon(0.1));  // 18 states, 0.3 m away
  CHECK(near < far / 50);

  ctl.setCommand(BoxerCommand::punch(0, scene.characters[1].def.boneIndex("head")));
  const auto punch = ctl.evaluate(now, {}, hold);
  CHECK_FALSE(punch.hit);
  CHECK(punch.terms.punch > s.costs.punchMiss * 0.5);  // the miss penalty

  ctl.setCommand(BoxerCommand::guard());
  CHECK(ctl.evaluate(now, {}, hold).terms.guard > 0);
}

TEST_CASE("chosen actions are identical at 1, 2 and 4 threads", "[controller][determinism]") {
  // 40 ticks: past the first landed punches (the rollouts whose contacts once left their
  // mark on the worker's collision order: 6 ticks passed while 9 diverged).
  SceneDef scene = test::ringScene();
  ControllerOptions s = boxerSettings();
  s.evaluationsPerTick = 45;
  std::vector<std::vector<double>> reference;
  for (int threads : {1, 2, 4}) {
    World match(scene);
    BoxerController ctl(scene, 0, s, threads);
    ctl.setCommand(BoxerCommand::punch(0, scene.characters[1].def.boneIndex("head")));
    std::vector<std::vector<double>> actions;
    for (int t = 0; t < 40; ++t) {
      auto a = ctl.tick(match.capture(), {});
      actions.emplace_back(a.begin(), a.end());
      match.setTargets(0, actions.back());
      match.step();
      match.step();
    }
    if (reference.empty()) reference = actions;
    INFO(threads << " threads");
    CHECK(actions == reference);
  }
}

TEST_CASE("a rollout is a function of the state and the plan alone, whatever its worker ran before", "[controller][determinism]") {
  // Before the fixed collision order, the first evaluation of the chosen plan after a
  // tick differed from the next in 5 of 30 ticks (a punch that landed, then did not).
  SceneDef scene = test::ringScene();
  ControllerOptions s = boxerSettings();
  s.evaluationsPerTick = 45;
  World match(scene);
  BoxerController ctl(scene, 0, s, 2);
  ctl.setCommand(BoxerCommand::punch(0, scene.characters[1].def.boneIndex("head")));
  int hits = 0;
  for (int t = 0; t < 30; ++t) {
    const WorldState now = match.capture();
    auto a = ctl.tick(now, {});
    INFO("tick " << t);
    for (int worker : {0, 1}) {
      const RolloutResult again = ctl.evaluate(now, {}, ctl.plan(), worker);
      CHECK(again.terms.task() == ctl.stats().bestTerms.task());  // outside a tick there is no commitment term
      hits += again.hit;
    }
    std::vector<double> act(a.begin(), a.end());
    match.setTargets(0, act);
    match.step();
    match.step();
  }
  CHECK(hits > 0);  // the rollouts did make contact
}

TEST_CASE("a wall-clock deadline returns the best so far", "[controller]") {
  SceneDef scene = test::ringScene();
  ControllerOptions s = boxerSettings();
  s.evaluationsPerTick = 0;
  s.deadlineSeconds = 0.002;
  BoxerController ctl(scene, 0, s, 1);
  World w(scene);
  ctl.setCommand(BoxerCommand::moveHand(0, {0.4, 0.2, 1.4}));
  ctl.tick(w.capture(), {});  // a previous plan to continue
  const WorldState now = w.capture();
  const TargetPlan continued = shiftPlan(ctl.plan());
  auto a = ctl.tick(now, {});
  CHECK(a.size() == 16);
  CHECK(ctl.stats().deadlineReached);
  // What it returns is the plan it scored best, no worse than continuing the previous
  // one (always among the candidates), and the action is that plan's first tick.
  const double best = ctl.evaluate(now, {}, ctl.plan()).cost();
  CHECK(best == ctl.stats().bestCost);
  CHECK(best <= ctl.evaluate(now, {}, continued).cost());
  std::vector<double> first(a.size());
  evaluatePlan(ctl.plan(), 1, ctl.lowerLimits(), ctl.upperLimits(), first);
  CHECK(std::vector<double>(a.begin(), a.end()) == first);
  CHECK(ctl.stats().evaluations >= 1);
  CHECK(ctl.stats().wallSeconds < 1.0);
}

TEST_CASE("broken controller settings name the field", "[controller][settings]") {
  const CharacterDef boxer = loadCharacter(assetPath("characters/boxer.json"));
  auto doc = nlohmann::json::parse(JsonField::readFile(assetPath("controllers/boxer.json")));
  const test::TempDir dir;
  const std::string path = dir.file("sparring-test-controller.json");
  auto check = [&](const nlohmann::json& d, const std::string& expected) {
    std::ofstream(path) << d.dump();
    CHECK_THROWS_WITH(loadControllerSettings(path, boxer), Catch::Contains(expected));
  };
  auto d = doc;
  d["population"] = 2;
  check(d, "population: must be between 4 and 4096");
  d = doc;
  d["costs"]["pose_joint_weights"]["knee"] = 1;
  check(d, "costs.pose_joint_weights.knee: no joint named 'knee'");
  d = doc;
  d["optimizer"] = "adam";
  check(d, "optimizer: unknown optimizer 'adam'");
  d = doc;
  d["tick_hz"] = 60;  // the match rules own the tick rate
  check(d, "tick_hz: is no longer a controller setting: the match rules file owns the tick rate");
  d = doc;
  d["seeding"]["previous_best"] = 0.8;
  d["seeding"]["ready"] = 0.5;
  check(d, "seeding: previous_best + ready must not exceed 1");
  d = doc;
  d["punch_sigma_deg"] = 120;
  check(d, "punch_sigma_deg: must be at most 90 degrees");
}

TEST_CASE("a punch explores with its own step size, the other commands with sigma_deg", "[controller][settings]") {
  const CharacterDef boxer = loadCharacter(assetPath("characters/boxer.json"));
  auto doc = nlohmann::json::parse(JsonField::readFile(assetPath("controllers/boxer.json")));
  const test::TempDir dir;
  const std::string path = dir.file("sparring-test-controller-sigma.json");
  doc["sigma_deg"] = 12;
  doc["punch_sigma_deg"] = 30;
  std::ofstream(path) << doc.dump();
  const ControllerOptions both = loadControllerSettings(path, boxer);
  CHECK(both.sigma == Approx(12 * M_PI / 180));
  CHECK(both.punchSigma == Approx(30 * M_PI / 180));
  doc.erase("punch_sigma_deg");  // absent: a punch explores like every other command
  std::ofstream(path) << doc.dump();
  CHECK(loadControllerSettings(path, boxer).punchSigma == Approx(12 * M_PI / 180));
}

TEST_CASE("the AI commander is seeded and punches an opponent in reach", "[ai]") {
  // Two commanders with one seed decide alike tick after tick, while the world moves
  // (blue's arms swing); a third with another seed decides otherwise somewhere.
  SceneDef scene = test::ringScene();
  World w(scene);
  AiCommander a(0, 5, 0.8), b(0, 5, 0.8), other(0, 6, 0.8);
  bool punched = false;
  int differ = 0;
  std::vector<double> swing(w.dofCount(1));
  for (int t = 0; t < 90; ++t) {
    const BoxerCommand ca = a.decide(w, 1.0 / 30), cb = b.decide(w, 1.0 / 30), co = other.decide(w, 1.0 / 30);
    REQUIRE(ca.type == cb.type);
    REQUIRE(ca.hand == cb.hand);
    REQUIRE(ca.targetBone == cb.targetBone);
    REQUIRE(ca.point == cb.point);
    differ += co.type != ca.type || co.hand != ca.hand || co.targetBone != ca.targetBone || co.point != ca.point;
    punched = punched || ca.type == CommandType::Punch;
    for (size_t d = 0; d < swing.size(); ++d) swing[d] = 0.6 * std::sin(0.3 * t + d);
    w.setTargets(1, swing);
    w.step();
    w.step();
  }
  CHECK(punched);
  CHECK(differ > 0);
}

TEST_CASE("the AI commander guards against an incoming punch", "[ai]") {
  SceneDef scene = test::ringScene();
  World w(scene);
  for (int i = 0; i < 30; ++i) w.step();  // guards up
  // Blue's left hand flies at red's head.
  const Eigen::Vector3d head = w.bonePosition(0, w.character(0).boneIndex("head"));
  const int hand = w.character(1).effectors[w.character(1).effectorIndex("hand_l")].bone;
  const Eigen::Vector3d v = (head - w.bonePosition(1, hand)).normalized() * 5.0;
  dBodySetLinearVel(w.odeBody(1, hand), v.x(), v.y(), v.z());
  int guards = 0;
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    AiCommander ai(0, seed, 1.0);
    guards += ai.decide(w, 1.0 / 30).type == CommandType::Guard;
  }
  CHECK(guards >= 7);
}

TEST_CASE("commanded to guard, a boxer brings both hands up in front of its head", "[controller][scenarios]") {
  const Content content = loadContent();
  ControllerOptions s = content.controller;
  s.evaluationsPerTick = 30;
  // Mean distance of red's hands from their guard points (head + guard offset) over
  // the second half of 1 s, guarding or holding the ready stance.
  auto handsFromGuard = [&](bool guard) {
    OfflineMatch m(test::ringScene(), content.rules, s, s, 2);
    m.setPassive(0, !guard);
    m.setPassive(1, true);
    m.setCommand(0, BoxerCommand::guard());
    const World& w = m.world();
    const CharacterDef& red = w.character(0);
    const int head = red.boneIndex("head");
    double sum = 0;
    int n = 0;
    for (int t = 0; t < 30; ++t) {
      m.tick();
      if (t < 15) continue;
      for (int hand = 0; hand < 2; ++hand) {
        Eigen::Vector3d offset = s.guardOffset;
        if (hand == 1) offset.y() = -offset.y();
        const Eigen::Vector3d target =
            w.bonePosition(0, head) + Eigen::AngleAxisd(w.def().characters[0].yaw, Eigen::Vector3d::UnitZ()) * offset;
        sum += (w.effectorPosition(0, red.effectorIndex(hand == 0 ? "hand_l" : "hand_r")) - target).norm(), ++n;
      }
    }
    return sum / n;
  };
  const double guarded = handsFromGuard(true), ready = handsFromGuard(false);
  INFO("guarding " << guarded << " m, ready stance " << ready << " m from the guard points");
  CHECK(guarded < 0.10);
  CHECK(guarded < 0.5 * ready);
}

TEST_CASE("bench scenarios run at small budgets and report sane outcomes", "[scenarios]") {
  ScenarioOptions c;
  c = scenarioConfig(loadContent());
  c.settings.evaluationsPerTick = 30;
  c.threads = 2;
  c.trials = 2;
  SECTION("reach") {
    auto r = runReach(c);
    CHECK(r.trials == 2);
    CHECK(r.successes >= 1);
    CHECK(r.medianTime > 0);
    CHECK(r.medianTime <= 1.0);
    CHECK(r.evaluationsPerTick == Approx(29));  // 15 + 14 (the best so far is carried)
  }
  SECTION("punch") {
    auto r = runPunch(c);
    CHECK(r.successes >= 1);
    CHECK(r.extra.at("median_hit_momentum") >= c.settings.damage.minMomentum);
  }
  SECTION("guard") {
    // Whether a guard blocks a given scripted punch is chaotic: the count moves from
    // machine to machine (8 trials here gave 3 guarded vs 6 ready, on CI 7 vs 6; 20
    // trials at budget 15 give 11 vs 19). The blocking rate is a benchmark figure
    // (sparring-bench guard); the test below pins the guard pose itself. Here: the
    // scenario's punches land on a boxer that does not guard, and its counts are the
    // same at any thread count (the benchmark's figures are reproducible).
    c.settings.evaluationsPerTick = 15;
    c.trials = 4;
    auto r = runGuard(c);
    CHECK(r.trials == 4);
    const double guarded = r.extra.at("head_hits_guarded"), ready = r.extra.at("head_hits_ready_stance");
    CHECK(ready >= 2);
    c.threads = 1;
    const ScenarioResult serial = runGuard(c);
    CHECK(serial.extra.at("head_hits_guarded") == guarded);
    CHECK(serial.extra.at("head_hits_ready_stance") == ready);
  }
  SECTION("duel") {
    c.duelSeconds = 2;
    auto r = runDuel(c);
    CHECK(r.extra.at("red_hits") + r.extra.at("blue_hits") >= 1);  // 2 s is long enough for a punch to land
    double redTicks = 0;
    for (const auto& [key, value] : r.extra)
      if (key.rfind("red_", 0) == 0 && key.size() > 6 && key.substr(key.size() - 6) == "_ticks") redTicks += value;
    CHECK(redTicks == 60);  // one command per tick for 2 s
  }
  SECTION("throughput") {
    c.trials = 10;
    auto r = runThroughput(c);
    CHECK(r.trials == 30);                      // control ticks run: max(30, 3 x trials)
    CHECK(r.evaluationsPerTick == Approx(29));  // each spent its budget (15 + 14)
    CHECK(r.extra.at("rollout_us") > r.extra.at("rollout_physics_us") * 0.5);
    // Physics is most of a rollout: costs and hit checks add a few percent (0.02 measured).
    CHECK(r.extra.at("rollout_overhead_vs_its_physics") < 0.5);
  }
}

TEST_CASE("after a rewind the same hand can score again", "[controller][scenarios]") {
  // Regression: punch tracking kept the previous trial's contact times across
  // OfflineMatch::restore, so a hand that had scored could not score again.
  SceneDef scene = test::ringScene();
  const Content content = loadContent();
  ControllerOptions s = content.controller;
  s.evaluationsPerTick = 30;
  OfflineMatch m(scene, content.rules, s, s, 2);
  m.setPassive(1, true);
  const WorldState start = m.world().capture();
  const int head = scene.characters[1].def.boneIndex("head");
  for (int attempt = 0; attempt < 2; ++attempt) {
    m.restore(start);
    m.setCommand(0, BoxerCommand::punch(0, head));
    bool landed = false;
    for (int t = 0; t < 45 && !landed; ++t)
      for (const Hit& h : m.tick()) landed = landed || h.attacker == 0;
    INFO("attempt " << attempt);
    CHECK(landed);
  }
}

TEST_CASE("in a local match neither boxer sees the plan the other makes in the same tick", "[controller]") {
  // Regression: blue planned against the plan red had just made this tick, so blue
  // reacted a tick early and won 9 of 10 AI-vs-AI matches. Change only red's command:
  // blue's plan of that tick must not change.
  SceneDef scene = test::ringScene();
  const Content content = loadContent();
  ControllerOptions s = content.controller;
  s.evaluationsPerTick = 15;
  const int head = scene.characters[1].def.boneIndex("head");
  auto blueAfterRedCommand = [&](const BoxerCommand& red) {
    OfflineMatch m(scene, content.rules, s, s, 1);
    m.setCommand(1, BoxerCommand::punch(1, scene.characters[0].def.boneIndex("head")));  // red's motion matters to blue
    for (int t = 0; t < 3; ++t) m.tick();  // both boxers have plans
    m.setCommand(0, red);
    m.tick();
    return std::make_pair(m.controller(0).plan().knots, m.controller(1).plan().knots);
  };
  const auto [redPunch, bluePunch] = blueAfterRedCommand(BoxerCommand::punch(0, head));
  const auto [redGuard, blueGuard] = blueAfterRedCommand(BoxerCommand::guard());
  CHECK(redPunch != redGuard);    // red did change its plan
  CHECK(bluePunch == blueGuard);  // blue could not know yet
}

TEST_CASE("the controller's rollouts follow the opponent's known plan", "[controller]") {
  // Blue's known plan swings its head away (waist) and its hands; red's punch at blue's
  // head scores differently against it than against a blue that holds its pose.
  SceneDef scene = test::ringScene();
  World w(scene);
  for (int i = 0; i < 30; ++i) w.step();
  const WorldState now = w.capture();
  ControllerOptions s = boxerSettings();
  BoxerController red(scene, 0, s, 1), blue(scene, 1, s, 1);
  red.setCommand(BoxerCommand::punch(0, scene.characters[1].def.boneIndex("head")));
  std::vector<double> lo(blue.lowerLimits().begin(), blue.lowerLimits().end());
  const TargetPlan redPlan = holdPlan(w.targets(0), 6);
  // A plan that holds blue's current targets is what an empty model assumes.
  OpponentModel holding{holdPlan(w.targets(1), 6), 0};
  CHECK(red.evaluate(now, holding, redPlan).cost() == red.evaluate(now, {}, redPlan).cost());
  // Blue ducks to its lower limits: red's rollout sees it.
  OpponentModel ducking{holdPlan(lo, 6), 0};
  const RolloutResult vsHold = red.evaluate(now, {}, redPlan), vsDuck = red.evaluate(now, ducking, redPlan);
  CHECK(vsDuck.cost() != vsHold.cost());
  // The plan's age decides which part of it blue follows.
  TargetPlan swing = holdPlan(w.targets(1), 6);
  for (int i = swing.knots.size() / 2; i < swing.knots.size(); ++i) swing.knots[i] = lo[i % lo.size()];
  CHECK(red.evaluate(now, {swing, 0}, redPlan).cost() != red.evaluate(now, {swing, 12}, redPlan).cost());
}
