// The gait lab (self-imitation locomotion, part 1): the published creatures as data,
// FDI-MCTS's determinism and its cost terms, cycle detection and the cycle file.
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "controllers/locomotion/cycle.h"
#include "controllers/locomotion/cycle_search.h"
#include "controllers/locomotion/fdi_mcts.h"
#include "controllers/locomotion/gait_run.h"
#include "engine/json_fields.h"
#include "engine/scene_def.h"
#include "test_files.h"

using namespace sparring;

namespace {

SceneDef gaitScene(const std::string& name) { return loadScene(assetPath("scenes/" + name + ".json")); }

nlohmann::json characterJson(const std::string& name) {
  return nlohmann::json::parse(JsonField::readFile(assetPath("characters/" + name + ".json")));
}

FdiMctsOptions smallPlanner(uint64_t seed) {
  FdiMctsOptions s;
  s.trajectories = 8;
  s.horizon = 6;
  s.oldBest = 1, s.actorExact = 1, s.actorInformed = 1, s.free = 2, s.neighbour = 1;
  s.actor.trainEvery = 5;
  s.actor.minSamples = 5;
  s.actor.hiddenLayers = 2, s.actor.hiddenWidth = 16;
  s.seed = seed;
  return s;
}

// The executed controls of a few FDI-MCTS steps, concatenated.
std::vector<double> plannedControls(const SceneDef& scene, uint64_t seed, int threads, int steps) {
  World w(scene);
  FdiMcts planner(w, GaitTask(w, 0), smallPlanner(seed), threads);
  std::vector<double> all;
  for (int s = 0; s < steps; ++s) {
    const auto& u = planner.step(w);
    all.insert(all.end(), u.begin(), u.end());
  }
  all.push_back(static_cast<double>(w.stateHash()));
  return all;
}

}  // namespace

TEST_CASE("the published creatures load with their bone, joint and DOF counts, masses and state sizes", "[locomotion]") {
  struct Expect { const char* name; int bones, joints, dofs, state; double mass; };
  for (const Expect& e : {Expect{"wolf", 17, 16, 30, 87, 50}, Expect{"orc", 13, 12, 24, 69, 30}, Expect{"mech", 8, 7, 7, 37, 30}}) {
    INFO(e.name);
    const SceneDef scene = gaitScene(e.name);
    const CharacterDef& c = scene.characters.at(0).def;
    CHECK(static_cast<int>(c.bones.size()) == e.bones);
    CHECK(static_cast<int>(c.joints.size()) == e.joints);
    CHECK(c.dofCount() == e.dofs);
    CHECK(c.totalMass() == Approx(e.mass).epsilon(1e-3));
    CHECK_FALSE(c.rootAnchored);
    REQUIRE(c.locomotion.present);
    CHECK_FALSE(c.locomotion.feet.empty());
    World w(scene);
    CHECK(GaitTask(w, 0).stateSize() == e.state);
    // Dropped in its rest pose onto the ground, the creature does not blow up.
    const Eigen::Vector3d com = w.centerOfMass(0);
    GaitTask task(w, 0);
    for (int s = 0; s < 30; ++s) {
      const Eigen::Vector3d before = w.centerOfMass(0);
      w.step();
      REQUIRE_FALSE(task.broken(before, w));
    }
    CHECK(w.centerOfMass(0).z() < com.z());  // it fell onto its feet
    CHECK(w.centerOfMass(0).z() > 0.3);
  }
}

TEST_CASE("a locomotion block with a bad value is refused with the file and field named", "[locomotion][loader]") {
  auto refuse = [](nlohmann::json j, const std::string& message) {
    CHECK_THROWS_WITH(parseCharacter(j.dump(), "mech.json"), Catch::Contains(message));
  };
  nlohmann::json j = characterJson("mech");
  SECTION("a foot that is no effector") {
    j["locomotion"]["feet"] = {"foot_l", "knee"};
    refuse(j, "mech.json: locomotion.feet[1]: no effector named 'knee'");
  }
  SECTION("an unknown fall bone") {
    j["locomotion"]["fall_bones"].push_back("tail");
    refuse(j, "locomotion.fall_bones[6]: no bone named 'tail'");
  }
  SECTION("a tolerance that is not positive") {
    j["locomotion"]["angle_tolerance_deg"]["spine"] = 0;
    refuse(j, "locomotion.angle_tolerance_deg.spine");
  }
  SECTION("no end effectors") {
    j.erase("effectors");
    refuse(j, "locomotion: a locomotion character needs effectors");
  }
  SECTION("an unknown key") {
    j["locomotion"]["hands"] = nlohmann::json::array();
    refuse(j, "locomotion");
  }
  SECTION("an unknown solver method in a scene") {
    nlohmann::json scene = nlohmann::json::parse(JsonField::readFile(assetPath("scenes/mech.json")));
    scene["solver"]["method"] = "fast";
    CHECK_THROWS_WITH(parseScene(scene.dump(), "mech-scene.json", assetPath("scenes")),
                      Catch::Contains("solver.method: unknown solver method 'fast'"));
  }
}

TEST_CASE("a character without a locomotion block gets a clear error from the gait task", "[locomotion]") {
  World w(loadScene(assetPath("scenes/hopper.json")));
  CHECK_THROWS_WITH(GaitTask(w, 0), Catch::Contains("hopper") && Catch::Contains("no end effectors"));
}

TEST_CASE("the gait cost is low at rest over the feet and grows with each term's error", "[locomotion]") {
  World w(gaitScene("mech"));
  GaitTask task(w, 0);
  for (int s = 0; s < 60; ++s) w.step();  // settle on the ground in the rest pose
  const GaitTask::StepCost standing = task.stepCost(w);
  // Standing still misses the 1 m/s target by 1 m/s: (1 / 0.05)^2 = 400.
  CHECK(standing.velocity == Approx(400).epsilon(0.05));
  CHECK(standing.pose < 5);
  CHECK(standing.torque >= 0);
  GaitTask::StepCost moving;
  {
    WorldState s = w.capture();
    for (BodyState& b : s.bodies) b.linearVelocity[0] = 1.0;
    w.restore(s);
    moving = task.stepCost(w);
  }
  CHECK(moving.velocity < 0.01);  // on target, but for the settling bodies' last mm/s
  // Balance: the upper body moved 0.3 m sideways over feet that stay.
  GaitTask::StepCost leaning;
  {
    WorldState s = w.capture();
    double low = 1e9;
    for (const BodyState& b : s.bodies) low = std::min(low, b.position[2]);
    for (BodyState& b : s.bodies)
      if (b.position[2] > low + 0.3) b.position[1] += 0.3;
    w.restore(s);
    leaning = task.stepCost(w);
  }
  CHECK(leaning.balance > standing.balance + 1);
  // Pose and torque: the motors drive every joint to its upper limit, away from rest.
  World fresh(gaitScene("mech"));
  for (int s = 0; s < 60; ++s) fresh.step();
  const GaitTask::StepCost rest = GaitTask(fresh, 0).stepCost(fresh);
  std::vector<double> far;
  for (const auto& j : fresh.character(0).joints)
    for (const auto& d : j.dofs) far.push_back(d.lo + 0.9 * (d.hi - d.lo));
  fresh.setTargets(0, far);
  fresh.step();
  const GaitTask::StepCost pushing = GaitTask(fresh, 0).stepCost(fresh);
  CHECK(pushing.torque > 10 * rest.torque + 1e-6);
  for (int s = 0; s < 20; ++s) fresh.step();
  CHECK(GaitTask(fresh, 0).stepCost(fresh).pose > rest.pose + 5);
}

TEST_CASE("FDI-MCTS: the same seed gives the same gait at any thread count, another seed another", "[locomotion]") {
  const SceneDef scene = gaitScene("mech");
  const auto one = plannedControls(scene, 3, 1, 12);
  CHECK(plannedControls(scene, 3, 2, 12) == one);
  CHECK(plannedControls(scene, 3, 3, 12) == one);
  CHECK(plannedControls(scene, 4, 2, 12) != one);
}

TEST_CASE("FDI-MCTS keeps a creature up better than holding the rest pose", "[locomotion]") {
  // Pose and balance costs over a few seconds: planning must beat doing nothing.
  const SceneDef scene = gaitScene("mech");
  auto meanCost = [&](bool plan) {
    World w(scene);
    GaitTask task(w, 0);
    FdiMctsOptions s = smallPlanner(1);
    s.trajectories = 16, s.horizon = 10, s.free = 6;
    s.actor.enabled = false;
    FdiMcts planner(w, task, s, 2);
    double sum = 0;
    const int steps = 90;
    for (int t = 0; t < steps; ++t) {
      if (plan) planner.step(w);
      else w.step();
      const auto c = task.stepCost(w);
      sum += c.pose + c.balance + c.velocity;
    }
    return sum / steps;
  };
  const double passive = meanCost(false), planned = meanCost(true);
  INFO("passive " << passive << ", planned " << planned);
  CHECK(planned < 0.8 * passive);
}

TEST_CASE("FDI-MCTS trains its actor off the control loop and starts using it", "[locomotion]") {
  World w(gaitScene("mech"));
  FdiMctsOptions s = smallPlanner(2);
  // Enough training in this short run to learn something (the released rate, 1e-4 over
  // 5 epochs a call, needs thousands of steps).
  s.actor.learningRate = 1e-3;
  s.actor.epochs = 40;
  FdiMcts planner(w, GaitTask(w, 0), s, 2);
  const GaitTask task(w, 0);
  CHECK_FALSE(planner.actor().ready());
  std::vector<std::vector<double>> states, controls;
  for (int t = 0; t < 40; ++t) {
    std::vector<double> x(static_cast<size_t>(task.stateSize()));
    task.state(w, x);
    states.push_back(x);
    controls.push_back(planner.step(w));
  }
  REQUIRE(planner.actor().ready());
  CHECK(planner.actor().trainingCalls() >= 1);
  CHECK(std::isfinite(planner.actor().validationLoss()));
  // It learned the planner's controls: its predictions beat the best constant guess
  // (the mean control) on the states the planner acted in.
  const size_t n = controls[0].size();
  std::vector<double> mean(n, 0.0), predicted(n);
  for (const auto& c : controls)
    for (size_t i = 0; i < n; ++i) mean[i] += c[i] / controls.size();
  double actorError = 0, meanError = 0;
  for (size_t k = 0; k < states.size(); ++k) {
    planner.actor().predict(states[k].data(), predicted.data());
    for (size_t i = 0; i < n; ++i) {
      actorError += std::pow(predicted[i] - controls[k][i], 2);
      meanError += std::pow(mean[i] - controls[k][i], 2);
    }
  }
  INFO("squared error: actor " << actorError << ", mean control " << meanError);
  CHECK(actorError < 0.7 * meanError);
}

namespace {

// The mech with its pelvis held in the air, legs swinging with a 1 s period: a known cycle.
SceneDef swingingMech() {
  nlohmann::json j = characterJson("mech");
  j["root"]["anchored"] = true;
  SceneDef scene = gaitScene("mech");
  scene.characters[0].def = parseCharacter(j.dump(), "mech (anchored)");
  scene.characters[0].position.z() += 0.5;
  return scene;
}

void swing(World& w, int step) {
  std::vector<double> t(w.dofCount(0), 0.0);
  const double phase = 2 * M_PI * step / 30.0;
  t[1] = 0.5 * std::sin(phase), t[4] = -0.5 * std::sin(phase);  // the hips
  t[2] = 0.3 * std::cos(phase), t[5] = -0.3 * std::cos(phase);  // the knees
  w.setTargets(0, t);
  w.step();
}

}  // namespace

TEST_CASE("the cycle detector finds the period of a periodic motion", "[locomotion]") {
  World w(swingingMech());
  for (int s = 0; s < 90; ++s) swing(w, s);  // settle into the periodic motion
  CycleRecorder r(w, 0);
  int frames = 0;
  for (int s = 90; s < 300 && !r.add(w); ++s) swing(w, s), ++frames;
  REQUIRE(r.complete());
  const int length = static_cast<int>(r.cycle().frames.size());
  CHECK(length >= 28);
  CHECK(length <= 31);
  CHECK(r.cycle().frames.front().com.head<2>().norm() < 1e-12);  // recentred on the first frame
}

TEST_CASE("the closure search cuts a periodic motion at its period, closing as smoothly as a step", "[locomotion]") {
  World w(swingingMech());
  for (int s = 0; s < 90; ++s) swing(w, s);
  CycleSearchOptions settings;
  settings.windowFrames = 120;
  ClosedCycleSearch search(w, 0, settings);
  int s = 90;
  for (; s < 400 && !search.add(w); ++s) swing(w, s);
  REQUIRE(search.complete());
  const int length = static_cast<int>(search.cycle().frames.size());
  // The 30-frame period or a multiple of it, closing within the accepted ratio.
  CHECK(length % 30 == 0);
  CHECK(search.bestRatio() <= settings.acceptRatio);
  CHECK(search.cycle().frames.front().com.head<2>().norm() < 1e-12);
  CHECK(search.cycle().character == "mech");
  // A jump of a third of the period at the wrap is many steps long.
  std::vector<CycleFrame> frames(search.cycle().frames.begin(), search.cycle().frames.end());
  frames.push_back(frames[10]);  // the "closing" frame a third of a period on
  CHECK(bestClosure(frames, 30, 30).ratio > 3);
}

TEST_CASE("the closure search keeps the best cut so far and never accepts a motion that does not repeat", "[locomotion]") {
  World w(swingingMech());
  CycleSearchOptions settings;
  settings.windowFrames = 60;
  settings.maxFrames = 40;
  ClosedCycleSearch search(w, 0, settings);
  for (int s = 0; s < 200; ++s) {
    // Legs drift ever further: no pose comes back.
    std::vector<double> t(w.dofCount(0), 0.0);
    t[1] = t[4] = -0.6 + 1.2 * s / 200.0;
    t[2] = 0.4 * s / 200.0;
    w.setTargets(0, t);
    w.step();
    REQUIRE_FALSE(search.add(w));
  }
  CHECK(search.bestRatio() > settings.acceptRatio);
  search.restart();
  CHECK_FALSE(search.complete());
}

TEST_CASE("a motion that never repeats within the longest cycle is recorded over and over, never reported", "[locomotion]") {
  World w(swingingMech());
  CycleRecorder r(w, 0, 40);
  for (int s = 0; s < 200; ++s) {
    // Both legs sweep together, a triangle wave of 70 frames: within 40 frames a foot
    // only comes back to a place moving the other way, which is no repeat.
    std::vector<double> t(w.dofCount(0), 0.0);
    const double u = std::fmod(s, 70.0) / 35.0;
    t[1] = t[4] = 0.6 * (u < 1 ? u : 2 - u) - 0.3;
    w.setTargets(0, t);
    w.step();
    REQUIRE_FALSE(r.add(w));
  }
  CHECK(r.restarts() >= 3);
}

TEST_CASE("a cycle file round-trips exactly and restores the world bit for bit", "[locomotion]") {
  World w(swingingMech());
  CycleRecorder r(w, 0);
  for (int s = 0; s < 300 && !r.add(w); ++s) swing(w, s);
  REQUIRE(r.complete());
  test::TempDir dir;
  saveCycle(r.cycle(), dir.file("cycle.json"));
  const Cycle back = loadCycle(dir.file("cycle.json"));
  REQUIRE(back.frames.size() == r.cycle().frames.size());
  checkCycleFits(back, w, 0, "cycle.json");
  for (size_t i = 0; i < back.frames.size(); ++i) {
    CHECK(hashState(back.frames[i].state) == hashState(r.cycle().frames[i].state));
    CHECK(back.frames[i].effectorPosition == r.cycle().frames[i].effectorPosition);
    CHECK(back.frames[i].boneRotation[3].coeffs() == r.cycle().frames[i].boneRotation[3].coeffs());
  }
  w.restore(back.frames[5].state);
  CHECK(w.stateHash() == hashState(r.cycle().frames[5].state));

  SECTION("a truncated file") {
    std::string text = JsonField::readFile(dir.file("cycle.json"));
    std::ofstream(dir.file("cut.json")) << text.substr(0, text.size() / 2);
    CHECK_THROWS_WITH(loadCycle(dir.file("cut.json")), Catch::Contains("cut.json"));
  }
  SECTION("a broken field") {
    nlohmann::json j = nlohmann::json::parse(JsonField::readFile(dir.file("cycle.json")));
    j["frames"][2]["effectors"][1]["position"] = {1, 2};
    std::ofstream(dir.file("bad.json")) << j.dump();
    CHECK_THROWS_WITH(loadCycle(dir.file("bad.json")), Catch::Contains("bad.json: frames[2].effectors[1].position"));
  }
  SECTION("another character's cycle") {
    World wolf(gaitScene("wolf"));
    CHECK_THROWS_WITH(checkCycleFits(back, wolf, 0, "cycle.json"), Catch::Contains("cycle.json: character") &&
                                                                      Catch::Contains("'mech', not of 'wolf'"));
  }
  SECTION("a file of an unknown version") {
    nlohmann::json j = nlohmann::json::parse(JsonField::readFile(dir.file("cycle.json")));
    j["version"] = 2;
    std::ofstream(dir.file("future.json")) << j.dump();
    CHECK_THROWS_WITH(loadCycle(dir.file("future.json")), Catch::Contains("future.json") && Catch::Contains("version"));
  }
  SECTION("a file of another format") {
    std::ofstream(dir.file("policy.json")) << R"({"format": "sparring-policy", "version": 1})";
    CHECK_THROWS_WITH(loadCycle(dir.file("policy.json")), Catch::Contains("format"));
  }
}

TEST_CASE("a gait run counts falls, resets the creature and reports its rows", "[locomotion]") {
  GaitRunOptions o;
  o.seconds = 2;
  o.settleSeconds = 1;
  o.summarySeconds = 1;
  o.threads = 2;
  o.planner = smallPlanner(1);
  int calls = 0;
  const GaitRunResult r = runGait(gaitScene("orc"), o, [&](const GaitProgress&) { ++calls; });
  CHECK(r.rows.size() == 60);
  CHECK(calls == 60);
  CHECK(r.rows.back().time == Approx(2.0));
  CHECK(r.rows.back().falls == r.falls);
  for (size_t i = 1; i < r.rows.size(); ++i) CHECK(r.rows[i].falls >= r.rows[i - 1].falls);
  CHECK(r.timing.physics > 0);
}

namespace {

// The whole character rolled about its forward axis through the root: heading unchanged.
WorldState rolled(const World& w, double angle) {
  WorldState s = w.capture();
  const Eigen::Matrix3d r = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Quaterniond q(r);
  const Eigen::Vector3d pivot = w.bonePosition(0, w.character(0).rootBone);
  for (BodyState& b : s.bodies) {
    const Eigen::Vector3d p = r * (Eigen::Vector3d(b.position[0], b.position[1], b.position[2]) - pivot) + pivot;
    for (int k = 0; k < 3; ++k) b.position[k] = p[k];
    const Eigen::Quaterniond o = (q * Eigen::Quaterniond(b.quaternion[0], b.quaternion[1], b.quaternion[2], b.quaternion[3])).normalized();
    b.quaternion[0] = o.w(), b.quaternion[1] = o.x(), b.quaternion[2] = o.y(), b.quaternion[3] = o.z();
    const Eigen::Matrix3d m = o.toRotationMatrix();
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 4; ++j) b.rotation[i * 4 + j] = j < 3 ? m(i, j) : 0.0;
  }
  return s;
}

}  // namespace

TEST_CASE("cycle frames remove the character's heading, whatever the root bone's own axes", "[locomotion]") {
  // The wolf's pelvis capsule lies along the body (its x axis is vertical): heading must
  // come from the character's rest-pose forward, or a little roll swings it by 90 degrees.
  for (const char* name : {"wolf", "orc", "mech"}) {
    INFO(name);
    SceneDef straight = gaitScene(name), turned = straight;
    turned.characters[0].yaw = 1.0;
    World a(straight), b(turned);
    const CycleFrame fa = CycleRecorder(a, 0).frame(a), fb = CycleRecorder(b, 0).frame(b);
    for (size_t e = 0; e < fa.effectorPosition.size(); ++e)
      CHECK((fa.effectorPosition[e] - fb.effectorPosition[e]).norm() < 1e-9);
    for (size_t k = 0; k < fa.boneRotation.size(); ++k)
      CHECK(fa.boneRotation[k].angularDistance(fb.boneRotation[k]) < 1e-9);
    // Rolled by 5 degrees, the root-relative effectors move by the roll only (under 9 %
    // of their distance), not by a turn.
    World c(straight);
    c.restore(rolled(a, 5 * M_PI / 180));
    const CycleFrame fc = CycleRecorder(c, 0).frame(c);
    for (size_t e = 0; e < fa.effectorPosition.size(); ++e)
      CHECK((fa.effectorPosition[e] - fc.effectorPosition[e]).norm() < 0.09 * fa.effectorPosition[e].norm());
  }
}
