// What makes imitation walk: the reference replayed by its own controls (the oracle),
// residual actions, the heading-frame observation, the annealed time limit, the task
// speed, and the walking evaluation that counts falls.
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>
#include <random>

#include "controllers/envs/env_registry.h"
#include "controllers/locomotion/cycle_quality.h"
#include "controllers/locomotion/imitation_env.h"
#include "controllers/locomotion/walk_evaluation.h"
#include "engine/scene_def.h"
#include "test_files.h"

using namespace sparring;

namespace {

const std::string kMechCycle = test::testDataPath("mech-cycle.json");

SceneDef mechScene() { return loadScene(assetPath("scenes/mech.json")); }

ImitationOptions replaying(int maxSteps = 100) {
  ImitationOptions s;
  s.termination = parseTermination("none");
  s.actions = ImitationActions::Residual;
  s.maxSteps = maxSteps;
  return s;
}

}  // namespace

TEST_CASE("the zero residual action replays the cycle's own controls bit for bit", "[imitate][self-imitation]") {
  ImitationEnv env(mechScene(), loadCycle(kMechCycle), kMechCycle, replaying());
  const Cycle& cycle = env.cycle();
  const int n = static_cast<int>(cycle.frames.size());
  env.setStartFrame(2);
  Eigen::VectorXd obs(env.spec().observations), zero = Eigen::VectorXd::Zero(env.spec().actions);
  env.reset(1, obs);
  for (int k = 3; k < n; ++k) {
    INFO("frame " << k);
    const StepResult r = env.step(zero, obs);
    REQUIRE_FALSE(r.done());
    // The recorded step from frame k - 1 to k, exactly: the reward is 1 but for the task term.
    CHECK(env.world()->stateHash() == hashState(cycle.frames[k].state));
    CHECK(env.lastTerms().reward() == Approx(1).epsilon(1e-9));
  }
}

TEST_CASE("the oracle: the mech's reference alone earns nearly full reward for a cycle", "[imitate][self-imitation]") {
  const Cycle cycle = loadCycle(kMechCycle);
  const OracleRun run = replayReference(mechScene(), cycle, 0, 600);
  INFO("up " << run.secondsUp() << " s, " << run.rewardPerStep << " per step, first cycle " << run.firstCycleRewardPerStep);
  // Frame 0 follows the cycle's last frame only approximately (the closing jump), so the
  // first cycle is close to, not exactly, the reference; a reference stepped one frame
  // off (or not at all) scores far lower (below 0.8 on this cycle).
  CHECK(run.firstCycleRewardPerStep > 0.9);
  CHECK(run.steps > static_cast<int>(cycle.frames.size()));
  // Open loop, the drift takes it down in the end: what a policy must add is feedback.
  CHECK(run.rewardPerStep <= run.firstCycleRewardPerStep + 1e-9);

  const CycleClosure closure = cycleClosure(cycle);
  CHECK(closure.medianStepAngle > 0);
  CHECK(closure.medianStepEffector > 0);
  CHECK(closure.angleRatio() > 0);
}

TEST_CASE("the heading observation is the released state turned to the heading, with velocity, goal and phase", "[imitate][self-imitation]") {
  ImitationOptions released = replaying(), heading = replaying();
  heading.observation = ImitationObservation::Heading;
  ImitationEnv a(mechScene(), loadCycle(kMechCycle), kMechCycle, released);
  ImitationEnv b(mechScene(), loadCycle(kMechCycle), kMechCycle, heading);
  REQUIRE(b.spec().observations == a.spec().observations + 6);
  a.setStartFrame(5);
  b.setStartFrame(5);
  Eigen::VectorXd oa(a.spec().observations), ob(b.spec().observations);
  a.reset(1, oa);
  b.reset(1, ob);
  const int n = static_cast<int>(b.cycle().frames.size());
  const int dofs = b.spec().actions;
  // The DOF angles are the same; the last four values are the goal and the phase.
  const long releasedDofs = a.spec().observations - 1 - dofs, headingDofs = b.spec().observations - 4 - dofs;
  CHECK((oa.segment(releasedDofs, dofs) - ob.segment(headingDofs, dofs)).norm() < 1e-12);
  CHECK(ob[ob.size() - 2] == Approx(std::cos(2 * std::numbers::pi * 5 / n)));
  CHECK(ob[ob.size() - 1] == Approx(std::sin(2 * std::numbers::pi * 5 / n)));
  // The goal direction (cos, sin) is a unit vector, ahead of a character that walks forward.
  const double gx = ob[ob.size() - 4], gy = ob[ob.size() - 3];
  CHECK(std::hypot(gx, gy) == Approx(1));
  CHECK(gx > 0.5);
  // The root's linear velocity in the heading frame: the walking speed is mostly forward.
  CHECK(ob[5] > 0.2);
}

TEST_CASE("the training time limit anneals, and evaluation episodes last 20 s", "[imitate][self-imitation]") {
  ImitationOptions s = replaying(600);
  s.maxStepsStart = 15;
  s.maxStepsIterations = 100;
  ImitationEnv env(mechScene(), loadCycle(kMechCycle), kMechCycle, s);
  CHECK(env.spec().maxSteps == 15);
  env.setTrainingIteration(50);
  CHECK(env.spec().maxSteps == 308);
  env.setTrainingIteration(1000);
  CHECK(env.spec().maxSteps == 600);
  ImitationOptions timed = replaying();
  timed.maxSeconds = kImitationEvaluationSeconds;
  CHECK(ImitationEnv(mechScene(), loadCycle(kMechCycle), kMechCycle, timed).spec().maxSteps == 600);
  ImitationOptions bad = replaying();
  bad.maxStepsStart = 10;
  CHECK_THROWS_WITH(ImitationEnv(mechScene(), loadCycle(kMechCycle), kMechCycle, bad), Catch::Contains("annealed time limit"));
}

TEST_CASE("the task term can ask for the reference's own speed", "[imitate][self-imitation]") {
  ImitationOptions s = replaying();
  s.referenceSpeed = true;
  ImitationEnv env(mechScene(), loadCycle(kMechCycle), kMechCycle, s);
  CHECK(env.referenceSpeed() > 0.5);
  CHECK(env.referenceSpeed() < 1.5);
  CHECK(env.taskSpeed() == env.referenceSpeed());
  CHECK(ImitationEnv(mechScene(), loadCycle(kMechCycle), kMechCycle, replaying()).taskSpeed() == 1.0);
}

TEST_CASE("imitation options: bad names are refused by the env registry", "[imitate][self-imitation]") {
  CHECK_THROWS_WITH(parseImitationActions("torque"), Catch::Contains("absolute or residual"));
  CHECK_THROWS_WITH(parseImitationObservation("raw"), Catch::Contains("released or heading"));
  EnvOptions o;
  o.character = "mech";
  o.reference = kMechCycle;
  o.actions = "torque";
  CHECK_THROWS_WITH(makeEnv("imitate", assetDir(), o), Catch::Contains("target, residual"));
  o.actions = "target";
  o.taskSpeed = "fast";
  CHECK_THROWS_WITH(makeEnv("imitate", assetDir(), o), Catch::Contains("task speed 'fast'"));
  EnvOptions hopper;
  hopper.observation = "heading";
  CHECK_THROWS_WITH(makeEnv("hopper", assetDir(), hopper), Catch::Contains("options of env 'imitate'"));
  hopper.observation = "released";
  hopper.actions = "residual";
  CHECK_THROWS_WITH(makeEnv("hopper", assetDir(), hopper), Catch::Contains("unknown action mode"));
}

namespace {

// An imitate policy whose mean action is the constant a (through its squashed mean).
PolicyFile constantPolicy(double a, const std::string& actions) {
  PolicyFile p;
  p.env = "imitate";
  p.envOptions.character = "mech";
  p.envOptions.reference = kMechCycle;
  p.envOptions.actions = actions;
  auto env = makeEnv("imitate", assetDir(), p.envOptions);
  const EnvSpec& spec = env->spec();
  PolicyOptions c = TrainerOptions::selfImitation().policy;
  std::mt19937_64 rng(1);
  p.policy = GaussianPolicy(spec.observations, spec.low, spec.high, c, rng);
  Mlp& mean = p.policy.meanNet();
  mean.parameters().setZero();
  // sigmoid(logit) spans [-1, 1]: the output bias alone sets the action.
  const double s = (a + 1) / 2;
  mean.parameters().tail(spec.actions).setConstant(std::log(s / (1 - s)));
  return p;
}

}  // namespace

TEST_CASE("the walking evaluation counts a fall, and the reference replayed walks at its speed until it drifts", "[imitate][self-imitation]") {
  WalkEvaluationOptions s;
  s.episodes = 3;
  // Every joint near its limit: the mech folds up and falls in every episode.
  const WalkEvaluation folded = evaluateWalking(constantPolicy(-0.98, "target"), assetDir(), s);
  REQUIRE(folded.episodes.size() == 3);
  CHECK(folded.walked() == 0);
  for (const WalkEpisode& e : folded.episodes) {
    CHECK(e.fell);
    CHECK(e.seconds < 20);
  }
  // The zero residual: the reference's own controls; it moves forward while it stands.
  const WalkEvaluation replay = evaluateWalking(constantPolicy(0.0, "residual"), assetDir(), s);
  for (const WalkEpisode& e : replay.episodes) {
    INFO("from frame " << e.startFrame << ": " << e.seconds << " s, " << e.speed() << " m/s");
    CHECK(e.distance > 0.3);
  }
  // Different seeds start from different frames, and the same seed again is the same run.
  CHECK(evaluateWalking(constantPolicy(0.0, "residual"), assetDir(), s).episodes[1].distance == replay.episodes[1].distance);
  CHECK_THROWS_WITH(evaluateWalking(PolicyFile{}, assetDir(), s), Catch::Contains("imitate policy"));
}

TEST_CASE("after a push a low step reward ends no episode for the grace steps, a fall still does", "[imitate][self-imitation]") {
  auto run = [](int grace) {
    ImitationOptions s = replaying(300);
    s.termination = parseTermination("constant:0.9");  // the replay earns about 0.95 until pushed
    s.pushes = parsePushes("3000:3000:10:10");
    s.pushes.graceSteps = grace;
    ImitationEnv env(mechScene(), loadCycle(kMechCycle), kMechCycle, s);
    env.setStartFrame(0);
    Eigen::VectorXd obs(env.spec().observations), zero = Eigen::VectorXd::Zero(env.spec().actions);
    env.reset(1, obs);
    StepResult r;
    int steps = 0;
    while (!r.done()) r = env.step(zero, obs), ++steps;
    return std::make_pair(steps, r);
  };
  const auto [without, endWithout] = run(0);
  const auto [with, endWith] = run(1000);
  INFO("without grace: " << without << " steps, with: " << with);
  CHECK(endWithout.lowReward);
  CHECK(without > 10);  // the first push comes after 10 steps
  CHECK(with > without);
  CHECK_FALSE(endWith.lowReward);  // a fall or the time limit
}
