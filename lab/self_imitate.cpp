// `sparring-lab self-imitate`: the whole self-imitation pipeline in one command. A gait
// found from nothing (FDI-MCTS, DIR/gait/), a policy trained to imitate its cycle
// (DIR/train/), and an evaluation of whether that policy walks (DIR/evaluation.json).
// Each stage leaves its files, so a killed run continues with --resume where it stopped.
#include "lab/self_imitate.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "cli/shared_options.h"
#include "controllers/envs/env_registry.h"
#include "controllers/locomotion/cycle_quality.h"
#include "controllers/locomotion/gait_run.h"
#include "controllers/locomotion/walk_evaluation.h"
#include "engine/json_fields.h"
#include "lab/gait.h"
#include "lab/train.h"
#include "lab/train_parameters.h"

namespace sparring::lab {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

SelfImitationRecipe selfImitationRecipe(const std::string& character) {
  SelfImitationRecipe r;
  TrainRunOptions& t = r.train;
  t.env = "imitate";
  EnvOptions& e = t.envOptions;
  e.character = character;
  // Publication II's PPO (64 x 64, N 4096, 25 epochs of 256, lr 1e-4), with what made
  // it walk (docs/self-imitation.md has each lever's measurements):
  t.preset = "sil";
  e.actions = "residual";       // corrections to the reference's own controls
  e.residualScale = 0.5;
  e.observation = "heading";    // DeepMimic's frame, with the root's velocity
  t.set("normalize-observations", "on");
  t.set("init-std", "0.1");     // a small fixed noise: the action is what the mean learned
  t.set("policy-std", "fixed");
  t.set("gamma", "0.95"), t.set("lambda", "0.95");
  e.taskSpeed = "reference";    // walk at the cycle's own speed
  e.maxSteps = 600;             // 20-s training episodes, as long as the test
  e.pushes = "on";              // the released pushes while training
  e.pushGrace = 30;             // a push is not an imitation failure: TC waits a second
  e.termination = "curriculum:0.75:0.3";
  e.terminationIterations = 300;
  t.evalEvery = 20;
  t.evalEpisodes = 4;
  t.snapshotEvery = 10;
  t.set("envs", "2");
  t.threads = 2;
  if (character == "wolf") {
    // The released 64 x 36 exact-solver planning runs the wolf at 0.05x real time; 32 x 24
    // walks it at 0.9 m/s without a fall and cuts a cycle in under 3 minutes. Its cycle
    // closes well, and 4M steps already walk it under pushes.
    r.gaitSeconds = 90, r.settleSeconds = 25;
    r.trajectories = 32, r.horizon = 24;
    t.steps = 4000000;
  } else {
    r.gaitSeconds = 120, r.settleSeconds = 30;
    t.steps = 16000000;
  }
  return r;
}

namespace {

struct SelfImitateOptions {
  std::string character, out;
  uint64_t seed = 1;
  double hours = 1;
  bool resume = false;
  int threads = 2;
  long steps = 0;               // 0: the recipe's
  double gaitSeconds = 0;       // 0: the recipe's
  int episodes = 10;
  std::vector<std::string> set;  // NAME=VALUE training overrides
};

double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

nlohmann::json walkJson(const WalkEvaluation& w) {
  nlohmann::json list = nlohmann::json::array();
  for (const WalkEpisode& e : w.episodes)
    list.push_back({{"seed", e.seed}, {"start_frame", e.startFrame}, {"fell", e.fell}, {"seconds", e.seconds},
                    {"distance_m", e.distance}, {"speed_mps", e.speed()}, {"reward_per_step", e.rewardPerStep}});
  return list;
}

// The walking test: the settings' episodes without pushes, then under the released ones.
struct WalkTest {
  double seconds = 0;  // the episodes' length (a fallen episode's own is shorter)
  WalkEvaluation plain, pushed;
};
WalkTest walkTest(const PolicyFile& policy, const std::string& assets, WalkEvaluationOptions s) {
  WalkTest w;
  w.seconds = s.seconds;
  s.pushes = "off";
  w.plain = evaluateWalking(policy, assets, s);
  s.pushes = "on";
  w.pushed = evaluateWalking(policy, assets, s);
  return w;
}

// Its figures (evaluation.json and walk --json).
nlohmann::json walkFigures(const WalkTest& w) {
  return {{"episodes", w.plain.episodes.size()},
          {"episode_seconds", w.seconds},
          {"walked", w.plain.walked()},
          {"mean_speed_mps", w.plain.meanSpeed()},
          {"mean_reward_per_step", w.plain.meanRewardPerStep()},
          {"pushed_episodes", w.pushed.episodes.size()},
          {"pushed_walked", w.pushed.walked()},
          {"pushed_mean_speed_mps", w.pushed.meanSpeed()},
          {"episodes_detail", walkJson(w.plain)},
          {"pushed_episodes_detail", walkJson(w.pushed)}};
}

// The stages' wall times so far (a resumed run adds to them).
nlohmann::json readStageTimes(const fs::path& file) {
  if (!fs::exists(file)) return nlohmann::json::object();
  return nlohmann::json::parse(JsonField::readFile(file.string()));
}

void run(const SelfImitateOptions& o, const std::string& assets) {
  const auto start = Clock::now();
  const fs::path dir(o.out), gaitDir = dir / "gait", trainDir = dir / "train", times = dir / "stage_times.json";
  const SceneDef scene = loadGaitScene(assets, o.character);  // an unknown character fails here, before anything is written
  if (!o.resume && fs::exists(dir) && !fs::is_empty(dir))
    throw std::runtime_error(o.out + " is not empty; use --resume to continue the run in it, or another --out");
  fs::create_directories(dir);
  nlohmann::json stage = readStageTimes(times);
  auto record = [&](const char* name, double seconds) {
    stage[name] = stage.value(name, 0.0) + seconds;
    writeFileAtomically(times.string(), stage.dump(2) + "\n");
  };
  const double budget = o.hours * 3600;
  const double spentBefore = stage.value("gait", 0.0) + stage.value("train", 0.0) + stage.value("evaluation", 0.0);
  SelfImitationRecipe recipe = selfImitationRecipe(o.character);

  // 1. A gait, until its cycle is cut out.
  const fs::path cycleFile = gaitDir / "cycle.json";
  if (!fs::exists(cycleFile)) {
    GaitOptions g;
    g.character = o.character;
    g.out = gaitDir.string();
    g.seed = o.seed;
    g.threads = o.threads;
    g.seconds = o.gaitSeconds > 0 ? o.gaitSeconds : recipe.gaitSeconds;
    g.settle = std::min(recipe.settleSeconds, g.seconds / 2);
    g.stopAtCycle = true;
    g.detector = "closure";
    g.trajectories = recipe.trajectories;
    g.horizon = recipe.horizon;
    std::printf("self-imitate %s: 1/3 gait (FDI-MCTS, at most %.0f s simulated) -> %s\n", o.character.c_str(), g.seconds, g.out.c_str());
    std::fflush(stdout);
    const auto t0 = Clock::now();
    try {
      runGaitSearch(g, assets, true);
    } catch (const std::runtime_error& e) {
      record("gait", since(t0));
      throw std::runtime_error("self-imitate " + o.character + ": the gait found no cycle within its budget (" + e.what() +
                               "); try another --seed or a longer --gait-seconds");
    }
    record("gait", since(t0));
  } else {
    std::printf("self-imitate %s: 1/3 gait: %s is there\n", o.character.c_str(), cycleFile.c_str());
  }

  // 2. Imitation training.
  TrainRunOptions t = recipe.train;
  t.envOptions.reference = cycleFile.string();
  t.seed = o.seed;
  t.threads = o.threads;
  if (o.steps > 0) t.steps = o.steps;
  for (const std::string& assignment : o.set) {
    const auto eq = assignment.find('=');
    if (eq == std::string::npos || eq == 0) throw std::invalid_argument("--set: expected NAME=VALUE (got '" + assignment + "')");
    trainParameter(assignment.substr(0, eq)).parse(t, assignment.substr(eq + 1));
  }
  {
    const Cycle cycle = loadCycle(cycleFile.string());
    const CycleClosure closure = cycleClosure(cycle);
    const OracleRun oracle = replayReference(scene, cycle, 0, static_cast<int>(std::lround(kImitationEvaluationSeconds * cycle.rateHz)));
    std::printf("self-imitate %s: the cycle: %zu frames; closing jump %.1fx a step's (angles), %.1fx (effectors); its own controls "
                "replayed from frame 0 stay up %.1f s at %.3f per step\n",
                o.character.c_str(), cycle.frames.size(), closure.angleRatio(), closure.effectorRatio(), oracle.secondsUp(),
                oracle.rewardPerStep);
  }
  const bool trained = fs::exists(trainDir / "checkpoint.json");
  std::printf("self-imitate %s: 2/3 imitation training, %ld steps -> %s\n", o.character.c_str(), t.steps, trainDir.c_str());
  std::fflush(stdout);
  {
    const auto t0 = Clock::now();
    // The training time is written as it goes, so that a killed run's resume counts it.
    double recorded = 0;
    auto recordTraining = [&] {
      const double now = since(t0);
      record("train", now - recorded);
      recorded = now;
    };
    // Leave the evaluation its time: stop training when the budget is nearly spent.
    const double reserve = 120;
    auto stop = [&] {
      if (since(t0) - recorded > 30) recordTraining();
      return spentBefore + since(start) > budget - reserve;
    };
    const TrainSummary s = runTraining(t, trainDir.string(), trained, true, assets, singleProcess(), stop);
    recordTraining();
    if (s.steps < t.steps)
      std::printf("self-imitate %s: the %.2f-hour budget ended training at %ld of %ld steps\n", o.character.c_str(), o.hours, s.steps, t.steps);
  }

  // 3. Does it walk?
  std::printf("self-imitate %s: 3/3 evaluation: %d episodes of %.0f s, then again under pushes\n", o.character.c_str(), o.episodes,
              kImitationEvaluationSeconds);
  std::fflush(stdout);
  const auto t0 = Clock::now();
  const PolicyFile policy = loadPolicy((trainDir / "policy.json").string());
  WalkEvaluationOptions ws;
  ws.episodes = o.episodes;
  ws.seconds = kImitationEvaluationSeconds;
  ws.seed = 1000 + o.seed;
  const WalkTest walked = walkTest(policy, assets, ws);
  const WalkEvaluation &plain = walked.plain, &pushed = walked.pushed;
  record("evaluation", since(t0));
  double referenceSpeed = 0;
  {
    EnvOptions e = policy.envOptions;
    e.evaluation = true;
    auto env = makeEnv("imitate", assets, e);
    referenceSpeed = dynamic_cast<ImitationEnv&>(*env).referenceSpeed();
  }
  const nlohmann::json progress = nlohmann::json::parse(JsonField::readFile((trainDir / "config.json").string()));
  nlohmann::json out = walkFigures(walked);
  out["format"] = "sparring-self-imitation";
  out["version"] = 1;
  out["character"] = o.character;
  out["seed"] = o.seed;
  out["reference_speed_mps"] = referenceSpeed;
  out["wall_seconds"] = stage;
  out["train_steps"] = t.steps;
  out["train_config"] = progress;
  writeFileAtomically((dir / "evaluation.json").string(), out.dump(2) + "\n");
  const double total = stage.value("gait", 0.0) + stage.value("train", 0.0) + stage.value("evaluation", 0.0);
  std::printf("self-imitate %s: walked %d of %zu (%.2f m/s, reference %.2f m/s), under pushes %d of %zu; %.0f min in all -> %s\n",
              o.character.c_str(), plain.walked(), plain.episodes.size(), plain.meanSpeed(), referenceSpeed, pushed.walked(),
              pushed.episodes.size(), total / 60, (dir / "evaluation.json").c_str());
}

}  // namespace

void addWalkCommand(CLI::App& app, const std::string& assets) {
  auto* cmd = app.add_subcommand("walk", "Does an imitate policy walk? Its mean action over 20-s episodes from cycle frames drawn by "
                                         "seed, with and without the released pushes: falls and speeds");
  static std::string policyFile, json;
  static WalkEvaluationOptions s;
  cmd->add_option("--policy", policyFile, "An imitate policy (sparring-lab train writes DIR/policy.json)")->required();
  cmd->add_option("--episodes", s.episodes, "Episodes per condition")->capture_default_str()->check(CLI::Range(1, 10000));
  cmd->add_option("--seconds", s.seconds, "Episode length")->capture_default_str()->check(CLI::Range(0.1, 3600.0));
  cli::addSeed(*cmd, s.seed, "Episode e starts from the frame that seed + e draws");
  cmd->add_option("--json", json, "Also write the figures to this JSON file");
  cmd->callback([&assets] {
    const WalkTest walked = walkTest(loadPolicy(policyFile), assets, s);
    const WalkEvaluation &plain = walked.plain, &pushed = walked.pushed;
    std::printf("walk %s: walked %d of %zu (%.2f m/s, %.3f per step); under pushes %d of %zu (%.2f m/s)\n", policyFile.c_str(),
                plain.walked(), plain.episodes.size(), plain.meanSpeed(), plain.meanRewardPerStep(), pushed.walked(), pushed.episodes.size(),
                pushed.meanSpeed());
    if (!json.empty()) writeFileAtomically(json, walkFigures(walked).dump(2) + "\n");
  });
}

void addCycleCommand(CLI::App& app, const std::string& assets) {
  auto* cmd = app.add_subcommand("cycle", "How good a reference a gait cycle is: its speed, how its end joins its start, and its own "
                                          "controls replayed open loop from each of some frames (the best a policy can hope for)");
  static std::string character, reference, json;
  static double seconds = kImitationEvaluationSeconds;
  static int starts = 6;
  cmd->add_option("--character", character, "The cycle's character (wolf, orc, mech)")->required();
  cmd->add_option("--reference", reference, "The cycle file (sparring-lab gait writes DIR/cycle.json)")->required();
  cmd->add_option("--seconds", seconds, "Longest replay")->capture_default_str()->check(CLI::Range(0.1, 3600.0));
  cmd->add_option("--starts", starts, "Replays from this many frames spread over the cycle")->capture_default_str()->check(CLI::Range(1, 1000));
  cmd->add_option("--json", json, "Also write the figures to this JSON file");
  cmd->callback([&assets] {
    const SceneDef scene = loadGaitScene(assets, character);
    const Cycle cycle = loadCycle(reference);
    checkCycleFits(cycle, World(scene), 0, reference);
    EnvOptions e;
    e.character = character, e.reference = reference, e.evaluation = true;
    const double speed = dynamic_cast<ImitationEnv&>(*makeEnv("imitate", assets, e)).referenceSpeed();
    const CycleClosure c = cycleClosure(cycle);
    std::printf("cycle %s: %zu frames (%.2f s) at %.2f m/s\n", reference.c_str(), cycle.frames.size(), cycle.frames.size() / cycle.rateHz, speed);
    std::printf("  closing jump: %.3f rad (%.1fx the median step of %.3f), effectors %.3f m (%.1fx the median %.3f)\n", c.closingAngle,
                c.angleRatio(), c.medianStepAngle, c.closingEffector, c.effectorRatio(), c.medianStepEffector);
    nlohmann::json replays = nlohmann::json::array();
    const int n = static_cast<int>(cycle.frames.size()), maxSteps = std::max(1, static_cast<int>(seconds * cycle.rateHz + 1e-9));
    for (int k = 0; k < std::min(starts, n); ++k) {
      const int frame = k * n / std::min(starts, n);
      const OracleRun r = replayReference(scene, cycle, frame, maxSteps);
      std::printf("  its controls from frame %2d: %s after %5.2f s, %.3f per step (first cycle %.3f)\n", frame, r.fell ? "fell" : "up",
                  r.secondsUp(), r.rewardPerStep, r.firstCycleRewardPerStep);
      replays.push_back({{"start_frame", frame}, {"fell", r.fell}, {"seconds", r.secondsUp()}, {"reward_per_step", r.rewardPerStep},
                         {"first_cycle_reward_per_step", r.firstCycleRewardPerStep}});
    }
    if (!json.empty())
      writeFileAtomically(json, nlohmann::json{{"frames", n}, {"speed_mps", speed}, {"closing_angle_rad", c.closingAngle},
                                               {"angle_ratio", c.angleRatio()}, {"closing_effector_m", c.closingEffector},
                                               {"effector_ratio", c.effectorRatio()}, {"replays", replays}}
                                        .dump(2) + "\n");
  });
}

void addSelfImitateCommand(CLI::App& app, const std::string& assets) {
  auto* cmd = app.add_subcommand("self-imitate",
                                 "Gait from nothing (FDI-MCTS), imitation training, and a walking test, in one resumable run: "
                                 "DIR/gait/, DIR/train/, DIR/evaluation.json");
  static SelfImitateOptions o;
  cmd->add_option("--character", o.character, "wolf, orc or mech (a character with a gait scene)")->required();
  cli::addOut(*cmd, o.out, "Run directory");
  cli::addSeed(*cmd, o.seed, "Seed of the gait search and the training");
  cmd->add_option("--hours", o.hours, "Wall-time budget: training stops early to leave the evaluation its time")
      ->capture_default_str()->check(CLI::Range(0.01, 1000.0));
  cli::addThreads(*cmd, o.threads, "Threads for the gait's rollouts, the envs and the update");
  cmd->add_option("--steps", o.steps, "Training steps (default: the recipe's)")->check(CLI::Range(1L, 1000000000L));
  cmd->add_option("--gait-seconds", o.gaitSeconds, "The gait search's budget in simulated seconds (default: the recipe's)")
      ->check(CLI::Range(1.0, 36000.0));
  cmd->add_option("--episodes", o.episodes, "Evaluation episodes (20 s each, from cycle frames drawn by seed)")->capture_default_str()->check(CLI::Range(1, 1000));
  cmd->add_option("--set", o.set, "NAME=VALUE: a training option instead of the recipe's (train's option names); repeatable");
  cli::addResume(*cmd, o.resume, "Continue the run in --out (a finished gait and checkpointed training are kept)");
  cmd->callback([&assets] { run(o, assets); });
}

}  // namespace sparring::lab
