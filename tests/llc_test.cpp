// Contact-based exploration (the LLC paper's data) and its file format.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>

#include "controllers/envs/env_registry.h"
#include "controllers/learning/locomotion_env.h"
#include "controllers/llc/exploration.h"
#include "engine/asset_error.h"
#include "engine/scene_def.h"
#include "test_files.h"

using namespace sparring;

namespace {

MakeLocomotionEnv locomotion(const std::string& name, int repeat = 12) {
  return [name, repeat] {
    EnvOptions o;
    o.actionRepeat = repeat;
    std::unique_ptr<Env> e = makeEnv(name, assetDir(), o);
    return std::unique_ptr<LocomotionEnv>(dynamic_cast<LocomotionEnv*>(e.release()));
  };
}

// A factory of env `name` with `task` at the LLCs' 10 Hz, as the high-level controllers take it.
std::function<std::unique_ptr<Env>()> taskEnv(const std::string& name, const std::string& task) {
  return [name, task] {
    EnvOptions o;
    o.task = task;
    o.actionRepeat = 12;
    return makeEnv(name, assetDir(), o);
  };
}

ExplorationData small(const std::string& method, int threads, uint64_t seed = 3, const std::string& env = "hopper") {
  ExplorationOptions o;
  o.method = method;
  o.tuples = 200;
  o.threads = threads;
  o.seed = seed;
  o.actionRepeat = 12;
  return explore(env, locomotion(env), o);
}

}  // namespace

TEST_CASE("exploration data is the same at 1 and 2 threads and chains each episode's steps", "[llc]") {
  for (const char* method : {"contact", "naive"}) {
    INFO(method);
    const ExplorationData one = small(method, 1), two = small(method, 2);
    CHECK(one.observations == two.observations);
    CHECK(one.actions == two.actions);
    CHECK(one.next == two.next);
    CHECK(small(method, 1, 4).observations != one.observations);
    const int per = one.stepsPerEpisode;
    CHECK(per == (std::string(method) == "contact" ? 5 : 100));
    for (long k = 0; k < one.size(); ++k) {
      CHECK(one.parent[k] == (k % per == 0 ? -1 : k - 1));
      // A continuation starts where its parent ended: the LLC's target sequences.
      if (one.parent[k] >= 0) CHECK(one.observations.col(k) == one.next.col(one.parent[k]));
    }
    CHECK(one.actions.cwiseAbs().maxCoeff() <= 1.0);
    CHECK(one.stepSeconds == Approx(0.096));
  }
}

TEST_CASE("contact starts touch down from above: none in the ground, most within a centimetre of it", "[llc]") {
  auto env = locomotion("walker2d")();
  ExplorationOptions o;
  o.tuples = 5;
  const ExplorationData ranges = explore("walker2d", locomotion("walker2d"), o);
  CHECK((ranges.jointHigh - ranges.jointLow).minCoeff() > 0.3);  // the air phase moved every joint
  std::mt19937_64 rng(5);
  int grounded = 0, touching = 0, n = 60;
  double lowest = 1e9, highest = -1e9;
  for (int i = 0; i < n; ++i) {
    CharacterPose p = contactStart(*env, ranges.jointLow, ranges.jointHigh, rng);
    grounded += env->touchesGround();
    lowest = std::min(lowest, p.rootPosition.z()), highest = std::max(highest, p.rootPosition.z());
    p.rootPosition.z() -= 0.011;
    Eigen::VectorXd obs(env->spec().observations);
    env->resetToPose(p, obs);
    touching += env->touchesGround();
  }
  CHECK(grounded == 0);
  // Half the starts get no extra height (p 0.5): those touch down within 1 cm.
  CHECK(touching >= n * 0.35);
  CHECK(touching <= n * 0.75);
  CHECK(highest - lowest > 0.3);  // poses and heights vary
}

TEST_CASE("an exploration file round-trips and bad files are named with their problem", "[llc]") {
  const ExplorationData d = small("contact", 1);
  const test::TempDir dir;
  const std::string path = dir.file("hopper-contact.bin");
  saveExploration(d, path);
  const ExplorationData back = loadExploration(path);
  CHECK(back.env == "hopper");
  CHECK(back.method == "contact");
  CHECK(back.actionRepeat == 12);
  CHECK(back.observationNames == d.observationNames);
  CHECK(back.observations == d.observations);
  CHECK(back.actions == d.actions);
  CHECK(back.next == d.next);
  CHECK(back.parent == d.parent);
  CHECK(back.jointLow == d.jointLow);
  // Truncated: the file names how many tuples it still holds.
  const auto size = std::filesystem::file_size(path);
  std::filesystem::resize_file(path, size - 100);
  CHECK_THROWS_WITH(loadExploration(path), Catch::Contains("truncated: it holds 199 of its 200 tuples"));
  std::ofstream(dir.file("cycle.json")) << "{\"format\": \"sparring-cycle\"}\n";
  CHECK_THROWS_WITH(loadExploration(dir.file("cycle.json")), Catch::Contains("not an exploration file"));
  std::ofstream(dir.file("v2.bin")) << "sparring-exploration 2\n{}\n";
  CHECK_THROWS_WITH(loadExploration(dir.file("v2.bin")), Catch::Contains("this build reads 'sparring-exploration 1'"));
  CHECK_THROWS_AS(loadExploration(dir.file("missing.bin")), AssetError);
}

#include "controllers/learning/adam.h"
#include "controllers/llc/llc.h"
#include "controllers/llc/llc_env.h"

TEST_CASE("pre-training makes an LLC track the data's continuations, and its file round-trips", "[llc]") {
  ExplorationOptions o;
  o.tuples = 3000;
  o.threads = 2;
  o.actionRepeat = 12;
  const ExplorationData data = explore("hopper", locomotion("hopper"), o);
  Llc llc = makeLlc(data, 2, {32, 32}, 1);
  CHECK(llc.policy.observations() == 3 * 11);
  CHECK(llcSamples(data, 2).size() == 2400);  // 4 of each 5-step episode's tuples go on a step
  auto env = locomotion("hopper")();
  const double before = trackingError(llc, *env, data, 60, 2);
  LlcPretraining p;
  p.horizon = 2, p.steps = 1500;
  Adam adam(llc.policy.meanParameters().size(), AdamOptions{.learningRate = 1e-3});
  long done = 0;
  double firstLoss = -1, lastLoss = -1;
  pretrainLlc(llc, adam, done, data, p, [&](long, double loss) { (firstLoss < 0 ? firstLoss : lastLoss) = loss; });
  CHECK(done == 1500);
  CHECK(lastLoss < 0.8 * firstLoss);
  const double after = trackingError(llc, *env, data, 60, 2), rest = trackingError(llc, *env, data, 60, 2, TrackingPolicy::HoldRest),
               recorded = trackingError(llc, *env, data, 60, 2, TrackingPolicy::RecordedActions);
  INFO("tracking error: " << before << " untrained, " << after << " trained, " << rest << " holding the rest pose, " << recorded
                          << " replaying the data's actions");
  CHECK(after < 0.6 * before);
  CHECK(after < 0.5 * rest);
  CHECK(recorded < after);  // the data's own actions are the floor
  const test::TempDir dir;
  saveLlc(llc, dir.file("llc.json"));
  const Llc back = loadLlc(dir.file("llc.json"));
  Eigen::VectorXd a(3), b(3);
  llc.act(data.observations.col(7), continuation(data, 7, 2), a);
  back.act(data.observations.col(7), continuation(data, 7, 2), b);
  CHECK(a == b);
  CHECK(back.horizon == 2);
  CHECK(back.stateSd == llc.stateSd);
}

TEST_CASE("an env acting through an LLC takes its H target states and refuses what does not fit", "[llc]") {
  ExplorationOptions o;
  o.tuples = 500;
  o.actionRepeat = 12;
  const ExplorationData data = explore("hopper", locomotion("hopper"), o);
  const test::TempDir dir;
  const std::string file = dir.file("llc.json");
  saveLlc(makeLlc(data, 3, {16}, 1), file);
  EnvOptions opts;
  opts.llc = file;
  opts.task = "walk";
  auto env = makeEnv("hopper", assetDir(), opts);
  CHECK(env->spec().actions == 3 * 11);
  CHECK(env->spec().stepSeconds == Approx(0.096));  // the LLC's control rate
  CHECK(env->spec().low.minCoeff() == -1);
  Eigen::VectorXd obs(env->spec().observations);
  env->reset(1, obs);
  const StepResult r = env->step(Eigen::VectorXd::Zero(33), obs);  // the data's mean states as targets
  CHECK(std::isfinite(r.reward));
  CHECK(obs.allFinite());
  CHECK_THROWS_WITH(makeEnv("walker2d", assetDir(), opts), Catch::Contains("is an LLC of 'hopper', not of 'walker2d'"));
  opts.actionRepeat = 4;
  CHECK_THROWS_WITH(makeEnv("hopper", assetDir(), opts), Catch::Contains("controls every 12 env steps, not every 4"));
  opts.actionRepeat = 0;
  CHECK_THROWS_WITH(makeEnv("pendulum", assetDir(), opts), Catch::Contains("ODE locomotion envs"));
  CHECK_THROWS_AS(makeLlc(data, 6, {16}, 1), std::invalid_argument);  // 5-step episodes: H is 1..5
}

#include "controllers/llc/trajectory_optimization.h"

TEST_CASE("offline trajectory optimization improves a task's return, the same at 1 and 2 threads", "[llc][hlc]") {
  // Step t's targets through an LLC of horizon 3: x[t], x[t+1], x[t+2], the last repeated.
  Eigen::VectorXd x(4 * 2);
  x << 0, 1, 10, 11, 20, 21, 30, 31;
  CHECK(stepAction(x, 1, 4, 0, 2) == Eigen::Vector2d(10, 11));
  Eigen::VectorXd w(6);
  w << 20, 21, 30, 31, 30, 31;
  CHECK(stepAction(x, 2, 4, 3, 2) == w);
  const auto make = taskEnv("hopper", "walk");
  TrajectoryOptimization o;
  o.episode.steps = 15, o.population = 8, o.iterations = 12, o.episode.seed = 2;
  const TrajectoryResult one = optimizeTrajectory(make, 0, 0, o);
  o.episode.threads = 2;
  const TrajectoryResult two = optimizeTrajectory(make, 0, 0, o);
  CHECK(one.bestReturn == two.bestReturn);
  CHECK(one.bestPerIteration == two.bestPerIteration);
  // The search moves: its population's mean return rises over the iterations, which a
  // random search from a fixed distribution (best of many draws) does not do.
  const auto mean3 = [](const std::vector<double>& v, size_t from) { return (v[from] + v[from + 1] + v[from + 2]) / 3; };
  INFO("mean return, first 3 iterations " << mean3(one.meanPerIteration, 0) << ", last 3 " << mean3(one.meanPerIteration, 9));
  CHECK(mean3(one.meanPerIteration, 9) > mean3(one.meanPerIteration, 0) + 0.2 * std::abs(mean3(one.meanPerIteration, 0)));
  CHECK(one.bestReturn == one.bestPerIteration.back());  // the replayed best is the best seen
  CHECK(static_cast<int>(one.actions.size()) == one.episodeSteps);
  CHECK(one.evaluations == 8 * 12);
}

#include "controllers/llc/random_shooting.h"

TEST_CASE("a locomotion env continues bit-identically from a snapshot, directly and through an LLC", "[llc][hlc]") {
  ExplorationOptions eo;
  eo.tuples = 300;
  eo.actionRepeat = 12;
  const test::TempDir dir;
  const std::string llcFile = dir.file("llc.json");
  saveLlc(makeLlc(explore("walker2d", locomotion("walker2d"), eo), 2, {16}, 1), llcFile);
  for (const bool throughLlc : {false, true}) {
    EnvOptions o;
    o.task = "walk";
    if (throughLlc) o.llc = llcFile;
    else o.actionRepeat = 12;
    auto env = makeEnv("walker2d", assetDir(), o);
    const int n = env->spec().actions;
    Eigen::VectorXd obs(env->spec().observations), first(obs.size()), again(obs.size());
    env->reset(4, obs);
    for (int t = 0; t < 3; ++t) env->step(Eigen::VectorXd::Constant(n, 0.3 * (t - 1)), obs);
    EnvSnapshot s;
    REQUIRE(env->snapshot(s));
    CHECK(s.steps == 3);
    std::vector<double> rewards;
    for (int t = 0; t < 4; ++t) rewards.push_back(env->step(Eigen::VectorXd::LinSpaced(n, -0.5, 0.8), first).reward);
    env->reset(9, obs);  // somewhere else entirely
    env->restore(s);
    for (int t = 0; t < 4; ++t) CHECK(env->step(Eigen::VectorXd::LinSpaced(n, -0.5, 0.8), again).reward == rewards[t]);
    CHECK(again == first);
  }
  auto pendulum = makeEnv("pendulum", assetDir());
  EnvSnapshot s;
  CHECK_FALSE(pendulum->snapshot(s));
  CHECK_THROWS_WITH(pendulum->restore(s), Catch::Contains("cannot continue from a snapshot"));
  CHECK_THROWS_WITH(runRandomShooting([] { return makeEnv("pendulum", assetDir()); }, RandomShooting{}), Catch::Contains("cannot branch rollouts"));
}

TEST_CASE("random shooting beats holding still on walk, the same at 1 and 2 threads, and its actions replay its return", "[llc][hlc]") {
  const auto make = taskEnv("walker2d", "walk");
  RandomShooting o;
  o.rollouts = 16, o.horizon = 6, o.episode.steps = 12, o.episode.seed = 5;
  const ShootingResult one = runRandomShooting(make, o);
  o.episode.threads = 2;
  const ShootingResult two = runRandomShooting(make, o);
  CHECK(one.totalReturn == two.totalReturn);
  CHECK(one.rewards == two.rewards);
  REQUIRE(static_cast<int>(one.actions.size()) == one.episodeSteps);
  CHECK(one.simulatedSteps == 16L * 6 * one.episodeSteps);
  // The executed episode is the env's own: reset with the start seed, the actions give the rewards.
  auto env = make();
  Eigen::VectorXd obs(env->spec().observations);
  env->reset(o.episode.startSeed, obs);
  double replayed = 0, still = 0;
  for (const auto& a : one.actions) replayed += env->step(a, obs).reward;
  CHECK(replayed == one.totalReturn);
  env->reset(o.episode.startSeed, obs);
  for (int t = 0; t < o.episode.steps; ++t) {
    const StepResult r = env->step(Eigen::VectorXd::Zero(env->spec().actions), obs);
    still += r.reward;
    if (r.terminated) break;
  }
  CHECK(one.totalReturn > still);
}

#include "controllers/llc/llc_reinforcement.h"

namespace {

// The LLC's deterministic Q (mean actions) over fixed continuation pairs of the data.
double meanActionQ(const Llc& llc, const std::vector<const Llc*>& children, const ExplorationData& data, LocomotionEnv& env) {
  const std::vector<long> pairs = llcSamples(data, llc.horizon);
  const Eigen::VectorXd w = trackingWeights(llc.observationNames);
  Eigen::VectorXd a(llc.policy.actions());
  double total = 0;
  int count = 0;
  for (size_t i = 0; i < pairs.size(); i += 7, ++count) {
    const Eigen::MatrixXd g = continuation(data, pairs[i], llc.horizon);
    llc.act(data.observations.col(pairs[i]), g, a);
    total += LlcReinforcer::attempt(env, llc, children, data.observations.col(pairs[i]), g, a, w);
  }
  return total / count;
}

}  // namespace

TEST_CASE("the LLC's RL stage raises its Q toward the data's continuations, the same at 1 and 2 threads", "[llc]") {
  ExplorationOptions eo;
  eo.tuples = 600;
  eo.actionRepeat = 12;
  eo.seed = 8;
  const ExplorationData data = explore("hopper", locomotion("hopper"), eo);
  auto env = locomotion("hopper")();
  Llc child = makeLlc(data, 1, {16}, 3);
  LlcReinforcement o;
  o.samples = 400, o.updates = 60, o.batch = 64, o.seed = 4;
  std::vector<Eigen::VectorXd> parameters;
  for (const int threads : {1, 2}) {
    Llc llc = makeLlc(data, 2, {16}, 5);
    o.threads = threads;
    LlcReinforcer r(llc, {&child}, data, locomotion("hopper"), o);
    const double before = meanActionQ(llc, {&child}, data, *env);
    for (long it = 0; it < 6; ++it) CHECK(r.iterate(it).simulatedSteps == 400 * 2);
    const double after = meanActionQ(llc, {&child}, data, *env);
    INFO("mean-action Q " << before << " -> " << after);
    CHECK(after > before);
    parameters.push_back(llc.policy.meanParameters());
  }
  CHECK(parameters[0] == parameters[1]);
  Llc three = makeLlc(data, 3, {16}, 5);
  CHECK_THROWS_WITH(LlcReinforcer(three, {&child}, data, locomotion("hopper"), o), Catch::Contains("needs its 2 children"));
  CHECK_THROWS_WITH(LlcReinforcer(three, {&child, &child}, data, locomotion("hopper"), o), Catch::Contains("child 1 is not an LLC of horizon 2"));
  o.samples = 401;
  Llc one = makeLlc(data, 1, {16}, 5);
  CHECK_THROWS_WITH(LlcReinforcer(one, {}, data, locomotion("hopper"), o), Catch::Contains("multiple of the repeats"));
}
