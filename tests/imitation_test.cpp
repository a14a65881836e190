// Imitating a gait's cycle (self-imitation locomotion, part 2): the imitation reward,
// Reference State Initialization, the reference's stepping and wrapping, and the
// termination rules.
#include <catch2/catch.hpp>
#include <cmath>
#include <set>

#include "controllers/locomotion/imitation_env.h"
#include "engine/scene_def.h"
#include "test_files.h"

using namespace sparring;

namespace {

const std::string kMechCycle = test::testDataPath("mech-cycle.json");

SceneDef gaitScene(const std::string& name) { return loadScene(assetPath("scenes/" + name + ".json")); }

ImitationEnv mechEnv(ImitationOptions s = {}) { return ImitationEnv(gaitScene("mech"), loadCycle(kMechCycle), kMechCycle, s); }

ImitationOptions noTermination(int maxSteps = 100) {
  ImitationOptions s;
  s.termination = parseTermination("none");
  s.maxSteps = maxSteps;
  return s;
}

}  // namespace

TEST_CASE("a character exactly on its reference frame gets imitation reward 1, and less off it", "[imitate]") {
  ImitationEnv env = mechEnv();
  const Cycle& cycle = env.cycle();
  World world(gaitScene("mech"));
  CycleRecorder framer(world, 0);
  for (int k : {0, 7, static_cast<int>(cycle.frames.size()) - 1}) {
    INFO("frame " << k);
    world.restore(cycle.frames[k].state);
    const CycleFrame now = framer.frame(world);
    // Anchored where the character stands, as a reset at this frame anchors it.
    Eigen::Vector3d com = cycle.frames[k].com;
    com.head<2>() = world.centerOfMass(0).head<2>();
    const ImitationTerms on = imitationTerms(now, cycle.frames[k], com);
    CHECK(on.pose == Approx(0).margin(1e-12));
    CHECK(on.effectors == Approx(0).margin(1e-12));
    CHECK(on.reward() == Approx(1).epsilon(1e-12));
    // Against a frame a third of a cycle away, every term but the COM's grows.
    const int other = (k + static_cast<int>(cycle.frames.size()) / 3) % static_cast<int>(cycle.frames.size());
    const ImitationTerms off = imitationTerms(now, cycle.frames[other], com);
    CHECK(off.pose > 1e-3);
    CHECK(off.effectors > 1e-4);
    CHECK(off.reward() < 0.95);
  }
}

TEST_CASE("each episode starts exactly at a uniformly drawn cycle frame", "[imitate]") {
  ImitationEnv env = mechEnv();
  const int n = static_cast<int>(env.cycle().frames.size());
  Eigen::VectorXd obs(env.spec().observations);
  std::set<int> seen;
  for (uint64_t seed = 1; seed <= 300; ++seed) {
    env.reset(seed, obs);
    const int k = env.referenceFrame();
    REQUIRE(k >= 0);
    REQUIRE(k < n);
    seen.insert(k);
    if (seed <= 5) {
      CHECK(env.world()->stateHash() == hashState(env.cycle().frames[k].state));  // restored bit for bit
      CHECK(obs[obs.size() - 1] == Approx(static_cast<double>(k) / n));         // the phase
    }
  }
  CHECK(static_cast<int>(seen.size()) == n);
  env.setStartFrame(3);
  env.reset(99, obs);
  CHECK(env.referenceFrame() == 3);
  CHECK_THROWS_WITH(env.setStartFrame(n), Catch::Contains("outside the cycle"));
}

TEST_CASE("the reference advances one frame per step and wraps re-anchored to the character", "[imitate]") {
  ImitationEnv env = mechEnv(noTermination());
  const Cycle& cycle = env.cycle();
  const int n = static_cast<int>(cycle.frames.size());
  env.setStartFrame(n - 3);
  Eigen::VectorXd obs(env.spec().observations), hold(env.spec().actions);
  env.reset(1, obs);
  // Hold the recorded targets: the character stays near its gait for a few steps.
  const auto& targets = cycle.frames[n - 3].state.targets;
  const CharacterDef& c = env.world()->character(0);
  int d = 0;
  for (const JointDef& j : c.joints)
    for (const DofDef& dof : j.dofs) {
      hold[d] = 2 * (targets[d] - dof.lo) / (dof.hi - dof.lo) - 1;
      ++d;
    }
  const double stride = (cycle.frames.back().com - cycle.frames.front().com).head<2>().norm() * n / (n - 1.0);
  REQUIRE(stride > 0.1);
  for (int s = 1; s <= 5; ++s) {
    const Eigen::Vector2d before = env.world()->centerOfMass(0).head<2>();
    const StepResult r = env.step(hold, obs);
    REQUIRE_FALSE(r.done());
    CHECK(env.referenceFrame() == (n - 3 + s) % n);
    CHECK(obs[obs.size() - 1] == Approx(static_cast<double>(env.referenceFrame()) / n));
    if (env.referenceFrame() == 0) {
      // After the wrap the COM target is a step ahead of where the character was, not
      // back at the cycle's start a stride behind.
      const double gap = (env.referenceCom().head<2>() - before).norm();
      CHECK(gap < stride / 4);
    }
  }
}

TEST_CASE("termination rules: the curriculum's schedule, constants, none, and bad names", "[imitate]") {
  const TerminationRule tc = parseTermination("curriculum");
  CHECK(tc.threshold(0) == Approx(0.75));
  CHECK(tc.threshold(2500) == Approx(0.625));
  CHECK(tc.threshold(5000) == Approx(0.5));
  CHECK(tc.threshold(90000) == Approx(0.5));
  CHECK(parseTermination("constant:0.25").threshold(0) == Approx(0.25));
  CHECK(parseTermination("constant:0.25").threshold(7000) == Approx(0.25));
  CHECK(parseTermination("constant:0.25").name() == "constant:0.25");
  CHECK(std::isinf(parseTermination("none").threshold(3)));
  const TerminationRule low = parseTermination("curriculum:0.75:0.3");
  CHECK(low.threshold(2500) == Approx(0.525));
  CHECK(low.threshold(5000) == Approx(0.3));
  CHECK(low.name() == "curriculum:0.75:0.3");
  CHECK(parseTermination("curriculum").name() == "curriculum");
  CHECK_THROWS_WITH(parseTermination("curriculum:0.75"), Catch::Contains("curriculum:FROM:TO"));
  CHECK_THROWS_WITH(parseTermination("curriculum:0.75:1.5"), Catch::Contains("curriculum:FROM:TO"));
  CHECK_THROWS_WITH(parseTermination("constant:2"), Catch::Contains("in (0, 1]"));
  CHECK_THROWS_WITH(parseTermination("constant:"), Catch::Contains("in (0, 1]"));
  CHECK_THROWS_WITH(parseTermination("sometimes"), Catch::Contains("curriculum, curriculum:FROM:TO, none or constant:X"));
}

TEST_CASE("a step reward below the threshold terminates, the time limit truncates, a fall ends with zero", "[imitate]") {
  Eigen::VectorXd obs, zero;
  {
    ImitationOptions s;
    s.termination = parseTermination("constant:1");  // nothing reaches 1 after a step
    ImitationEnv env = mechEnv(s);
    obs.resize(env.spec().observations), zero = Eigen::VectorXd::Zero(env.spec().actions);
    env.reset(1, obs);
    const StepResult r = env.step(zero, obs);
    CHECK(r.terminated);
    CHECK(r.reward > 0);  // the step's reward is kept; only the episode ends
  }
  {
    ImitationOptions s = noTermination(7);
    ImitationEnv env = mechEnv(s);
    env.reset(1, obs);
    StepResult r;
    int steps = 0;
    while (!r.done() && steps < 100) r = env.step(zero, obs), ++steps;
    // Seven steps (0.12 s) from a reference frame are too short to fall: the limit ends it.
    CHECK_FALSE(r.terminated);
    CHECK(steps == 7);
    CHECK(r.truncated);
  }
  {
    // The curriculum's threshold follows the training iteration it is told.
    ImitationEnv env = mechEnv();
    CHECK(env.terminationThreshold() == Approx(0.75));
    env.setTrainingIteration(5000);
    CHECK(env.terminationThreshold() == Approx(0.5));
  }
  {
    // Every joint at a limit and no termination by reward: the mech folds up and a
    // fall bone meets the ground.
    ImitationEnv env = mechEnv(noTermination(1000));
    env.reset(1, obs);
    const Eigen::VectorXd folded = Eigen::VectorXd::Constant(env.spec().actions, -1);
    StepResult r;
    int steps = 0;
    while (!r.done() && steps < 300) r = env.step(folded, obs), ++steps;
    CHECK(r.terminated);
    CHECK(env.fallen());
    CHECK(r.reward == 0);
    CHECK(steps < 300);
  }
}

TEST_CASE("the same seed and actions give the same rewards bit for bit", "[imitate]") {
  auto run = [] {
    ImitationEnv env = mechEnv(noTermination(40));
    Eigen::VectorXd obs(env.spec().observations), a(env.spec().actions);
    env.reset(11, obs);
    std::vector<double> rewards;
    for (int s = 0; s < 40; ++s) {
      for (int i = 0; i < a.size(); ++i) a[i] = 0.3 * std::sin(0.2 * s + i);
      const StepResult r = env.step(a, obs);
      rewards.push_back(r.reward);
      if (r.done()) break;
    }
    return rewards;
  };
  CHECK(run() == run());
}

TEST_CASE("a cycle of another character, or at another rate, is refused before training", "[imitate]") {
  CHECK_THROWS_WITH(ImitationEnv(gaitScene("orc"), loadCycle(kMechCycle), kMechCycle),
                    Catch::Contains(kMechCycle));
  SceneDef faster = gaitScene("mech");
  faster.timestep = 1.0 / 60;
  CHECK_THROWS_WITH(ImitationEnv(faster, loadCycle(kMechCycle), kMechCycle), Catch::Contains("Hz"));
}

TEST_CASE("pushes parse from text and refuse bad ranges by name", "[imitate]") {
  CHECK_FALSE(parsePushes("off").enabled);
  const PushOptions on = parsePushes("on");
  CHECK(on.enabled);
  CHECK(on.minForce == 200);
  CHECK(on.maxInterval == 150);
  const PushOptions own = parsePushes("50:80:10:20");
  CHECK(own.enabled);
  CHECK(own.minForce == 50);
  CHECK(own.maxForce == 80);
  CHECK(own.minInterval == 10);
  CHECK(own.maxInterval == 20);
  for (const char* bad : {"sometimes", "50:80:10", "50:80:10:20:30", "80:50:10:20", "50:80:20:10", "50:80:0:20",
                          "50:80:1.5:20", "50:x:10:20", "50:80:10:"})
    CHECK_THROWS_WITH(parsePushes(bad), Catch::Contains(bad));
}

TEST_CASE("a push shoves the character during the next step only, and random pushes change the episode", "[imitate]") {
  auto comVelocityAfter = [](bool pushed) {
    ImitationEnv env = mechEnv(noTermination(40));
    Eigen::VectorXd obs(env.spec().observations), a = Eigen::VectorXd::Zero(env.spec().actions);
    env.setStartFrame(3);
    env.reset(5, obs);
    if (pushed) CHECK(env.push(Eigen::Vector3d(0, 4000, 0)));
    env.step(a, obs);
    return env.world()->centerOfMassVelocity(0);
  };
  const Eigen::Vector3d still = comVelocityAfter(false), shoved = comVelocityAfter(true);
  CHECK(shoved.y() - still.y() > 0.1);  // sideways, as pushed
  CHECK(std::abs(shoved.x() - still.x()) < std::abs(shoved.y() - still.y()));
  ImitationEnv env = mechEnv();
  Eigen::VectorXd obs(env.spec().observations);
  CHECK_FALSE(env.push(Eigen::Vector3d(std::nan(""), 0, 0)));

  // Released-style random pushes: the same seed and actions give another episode than without them.
  auto rewards = [](const std::string& pushes) {
    ImitationOptions s = noTermination(60);
    s.pushes = parsePushes(pushes);
    ImitationEnv e = mechEnv(s);
    Eigen::VectorXd o(e.spec().observations), a = Eigen::VectorXd::Zero(e.spec().actions);
    e.reset(7, o);
    std::vector<double> r;
    for (int t = 0; t < 60; ++t) {
      const StepResult step = e.step(a, o);
      r.push_back(step.reward);
      if (step.done()) break;
    }
    return r;
  };
  CHECK(rewards("off") != rewards("3000:3000:5:5"));
  CHECK(rewards("3000:3000:5:5") == rewards("3000:3000:5:5"));
}
