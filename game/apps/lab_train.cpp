#include "game/apps/lab_train.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "controllers/learning/policy_file.h"
#include "engine/json_fields.h"

namespace sparring::lab {

namespace fs = std::filesystem;

namespace {

std::vector<int> parseWidths(const std::string& text) {
  std::vector<int> out;
  std::stringstream in(text);
  std::string part;
  while (std::getline(in, part, ',')) {
    try {
      size_t used = 0;
      const int w = std::stoi(part, &used);
      if (used != part.size() || w < 1 || w > 4096) throw std::invalid_argument("");
      out.push_back(w);
    } catch (const std::exception&) {
      throw std::invalid_argument("--hidden: '" + part + "' is not a layer width (1-4096); expected e.g. 64,64");
    }
  }
  if (out.empty()) throw std::invalid_argument("--hidden: expected layer widths such as 64,64");
  return out;
}

std::string formatDuration(double s) {
  char buf[32];
  if (s < 60) std::snprintf(buf, sizeof buf, "%.0fs", s);
  else if (s < 3600) std::snprintf(buf, sizeof buf, "%dm%02ds", int(s) / 60, int(s) % 60);
  else std::snprintf(buf, sizeof buf, "%dh%02dm", int(s) / 3600, int(s) % 3600 / 60);
  return buf;
}

// After a resume, the rows past the checkpoint are replayed: drop them first.
void keepRowsUpTo(const fs::path& csv, long iteration) {
  std::ifstream in(csv);
  std::string line, kept;
  for (bool header = true; std::getline(in, line); header = false)
    if (header || (!line.empty() && std::strtol(line.c_str(), nullptr, 10) <= iteration)) kept += line + "\n";
  in.close();
  writeFileAtomically(csv.string(), kept);
}

}  // namespace

double meanOfLastFifth(std::vector<double> values) {
  values.erase(std::remove_if(values.begin(), values.end(), [](double x) { return !std::isfinite(x); }), values.end());
  if (values.empty()) return std::nan("");
  const size_t tail = std::max<size_t>(1, values.size() / 5);
  double sum = 0;
  for (size_t i = values.size() - tail; i < values.size(); ++i) sum += values[i];
  return sum / tail;
}

TrainerConfig TrainOptions::trainerConfig() const {
  Algorithm a;
  if (!parseAlgorithm(algo, a)) throw std::invalid_argument("--algo: unknown algorithm '" + algo + "' (ppo, ppo-cma, ppo-cma-m)");
  TrainerConfig c = TrainerConfig::defaults(a);
  c.seed = seed;
  c.totalSteps = steps;
  if (envs > 0) c.envs = envs;
  c.threads = threads;
  if (iterationSteps > 0) c.iterationSteps = iterationSteps;
  if (history > 0) c.history = history;
  if (clip > 0) c.clip = clip;
  if (learningRate > 0) c.learningRate = learningRate;
  if (gamma > 0) c.gamma = gamma;
  if (lambda > 0) c.lambda = lambda;
  if (returnLambda >= 0) c.returnLambda = returnLambda;
  if (criticLoss == "l1") c.criticLoss = CriticLoss::Absolute;
  else if (criticLoss == "l2") c.criticLoss = CriticLoss::Squared;
  else if (!criticLoss.empty()) throw std::invalid_argument("--critic-loss: '" + criticLoss + "' is not l1 or l2");
  if (observationScaling == "shrinking") c.observationScaling = ObservationScaling::Shrinking;
  else if (observationScaling == "running") c.observationScaling = ObservationScaling::Running;
  else if (!observationScaling.empty())
    throw std::invalid_argument("--observation-scaling: '" + observationScaling + "' is not running or shrinking");
  if (epochs > 0) c.epochs = epochs;
  if (minibatch > 0) c.minibatch = c.cmaMinibatch = minibatch;
  if (updateSteps > 0) c.updateSteps = updateSteps;
  if (initStd > 0) c.policy.initStd = initStd;
  if (!hidden.empty()) c.policy.hidden = c.valueHidden = parseWidths(hidden);
  return c;
}

nlohmann::json TrainOptions::toJson() const {
  return {{"format", "sparring-train"}, {"version", 1}, {"env", env}, {"algo", algo}, {"steps", steps}, {"seed", seed},
          {"envs", envs}, {"threads", threads}, {"iteration_steps", iterationSteps}, {"history", history},
          {"clip", clip}, {"learning_rate", learningRate}, {"gamma", gamma}, {"lambda", lambda}, {"critic_loss", criticLoss},
          {"return_lambda", returnLambda}, {"observation_scaling", observationScaling}, {"epochs", epochs},
          {"minibatch", minibatch}, {"update_steps", updateSteps}, {"hidden", hidden}, {"init_std", initStd}, {"eval_every", evalEvery},
          {"eval_episodes", evalEpisodes}, {"snapshot_every", snapshotEvery}};
}

TrainOptions TrainOptions::fromJson(const nlohmann::json& j, const std::string& file) {
  JsonField f(j, file, "");
  f.requireFormat("sparring-train");
  TrainOptions o;
  o.env = f["env"].string();
  o.algo = f["algo"].string();
  o.steps = static_cast<long>(f["steps"].number());
  o.seed = static_cast<uint64_t>(f["seed"].number());
  o.envs = f["envs"].integer();
  o.threads = f["threads"].integer();
  o.iterationSteps = f["iteration_steps"].integer();
  o.history = f["history"].integer();
  o.clip = f["clip"].number();
  o.learningRate = f["learning_rate"].number();
  o.gamma = f["gamma"].number();
  o.lambda = f["lambda"].number();
  // Runs made before the critic options existed used what are still the defaults.
  o.criticLoss = f.has("critic_loss") ? f["critic_loss"].string() : "";
  o.returnLambda = f.has("return_lambda") ? f["return_lambda"].number() : -1;
  o.observationScaling = f.has("observation_scaling") ? f["observation_scaling"].string() : "";
  o.epochs = f["epochs"].integer();
  o.minibatch = f["minibatch"].integer();
  o.updateSteps = f["update_steps"].integer();
  o.hidden = f["hidden"].string();
  o.initStd = f["init_std"].number();
  o.evalEvery = f["eval_every"].integer();
  o.evalEpisodes = f["eval_episodes"].integer();
  o.snapshotEvery = f["snapshot_every"].integer();
  return o;
}

void addTrainOptions(CLI::App& cmd, TrainOptions& o) {
  std::string names;
  for (const auto& n : envNames()) names += (names.empty() ? "" : ", ") + n;
  cmd.add_option("--env", o.env, "Environment (" + names + ")")->capture_default_str();
  cmd.add_option("--algo", o.algo, "ppo, ppo-cma or ppo-cma-m")->capture_default_str()->check(CLI::IsMember({"ppo", "ppo-cma", "ppo-cma-m"}));
  cmd.add_option("--steps", o.steps, "Environment steps to train for")->capture_default_str()->check(CLI::Range(1L, 1000000000L));
  cmd.add_option("--seed", o.seed, "Seed")->capture_default_str();
  cmd.add_option("--envs", o.envs, "Parallel environments (default: 1)")->check(CLI::Range(1, 256));
  cmd.add_option("--threads", o.threads, "Worker threads stepping the environments")->capture_default_str()->check(CLI::Range(1, 64));
  cmd.add_option("--iteration-steps", o.iterationSteps, "N: steps per iteration (default: PPO 2048, PPO-CMA 4000)")->check(CLI::Range(1, 10000000));
  cmd.add_option("--history", o.history, "H: PPO-CMA's variance history in iterations (default 9)")->check(CLI::Range(1, 1000));
  cmd.add_option("--clip", o.clip, "PPO's clip epsilon (default 0.2)")->check(CLI::Range(1e-6, 10.0));
  cmd.add_option("--lr", o.learningRate, "Adam learning rate (default: PPO 3e-4, PPO-CMA 5e-4)")->check(CLI::Range(1e-8, 1.0));
  cmd.add_option("--gamma", o.gamma, "Discount (default 0.99)")->check(CLI::Range(1e-6, 1.0));
  cmd.add_option("--lambda", o.lambda, "GAE lambda (default 0.95)")->check(CLI::Range(1e-6, 1.0));
  cmd.add_option("--critic-loss", o.criticLoss, "Critic loss: l1 (PPO-CMA's code) or l2 (default)")->check(CLI::IsMember({"l1", "l2"}));
  cmd.add_option("--return-lambda", o.returnLambda, "Lambda of the critic's targets, 1 = Monte Carlo (default: the GAE lambda)")
      ->check(CLI::Range(0.0, 1.0));
  cmd.add_option("--observation-scaling", o.observationScaling,
                 "running (mean and sd, updated every step; default) or shrinking (PPO-CMA's code: no centring, a scale "
                 "that only shrinks, updated once per iteration)")
      ->check(CLI::IsMember({"running", "shrinking"}));
  cmd.add_option("--epochs", o.epochs, "PPO epochs per iteration (default 10)")->check(CLI::Range(1, 1000));
  cmd.add_option("--minibatch", o.minibatch, "Minibatch size (default: PPO 64, PPO-CMA 512)")->check(CLI::Range(1, 1000000));
  cmd.add_option("--update-steps", o.updateSteps, "PPO-CMA Adam steps per network and iteration (default 100)")->check(CLI::Range(1, 100000));
  cmd.add_option("--hidden", o.hidden, "Hidden layer widths, e.g. 64,64 (default: PPO 64,64; PPO-CMA 128,128)");
  cmd.add_option("--init-std", o.initStd, "Initial policy std in half action ranges (default 0.5)")->check(CLI::Range(1e-4, 10.0));
  cmd.add_option("--eval-every", o.evalEvery, "Deterministic evaluation every K iterations")->capture_default_str()->check(CLI::Range(1, 100000));
  cmd.add_option("--eval-episodes", o.evalEpisodes, "Episodes per evaluation")->capture_default_str()->check(CLI::Range(1, 10000));
  cmd.add_option("--snapshot-every", o.snapshotEvery, "Policy snapshot every K iterations")->capture_default_str()->check(CLI::Range(1, 100000));
}

TrainSummary runTraining(const TrainOptions& o, const std::string& dir, bool resume, bool progress, const std::string& assets) {
  const TrainerConfig config = o.trainerConfig();
  makeEnv(o.env, assets);  // an unknown env fails here, before anything is written
  const fs::path root(dir), checkpoint = root / "checkpoint.json", csv = root / "progress.csv";
  if (!resume && fs::exists(checkpoint))
    throw std::runtime_error(dir + " already holds a run (checkpoint.json); use --resume to continue it or another --out");
  fs::create_directories(root / "snapshots");
  Trainer trainer(config, [&] { return makeEnv(o.env, assets); });
  if (resume && fs::exists(checkpoint)) {
    loadCheckpoint(checkpoint.string(), o.env, trainer);
    if (progress) std::fprintf(stderr, "resuming %s at %ld steps (iteration %ld)\n", dir.c_str(), trainer.steps(), trainer.iteration());
  }
  writeFileAtomically((root / "config.json").string(), o.toJson().dump(2) + "\n");
  const bool fresh = !fs::exists(csv) || trainer.iteration() == 0;
  if (!fresh) keepRowsUpTo(csv, trainer.iteration());
  std::ofstream log(csv, fresh ? std::ios::trunc : std::ios::app);
  if (!log) throw std::runtime_error("cannot write " + csv.string());
  if (fresh) log << "iteration,steps,episodes,mean_return,eval_return,policy_std,value_loss,steps_per_s,env_fraction\n";
  auto evalEnv = makeEnv(o.env, assets);
  TrainSummary s;
  std::vector<double> returns;
  double wall = 0, envWall = 0;
  long stepsAtStart = trainer.steps();
  double eval = std::nan(""), lastPrint = -1e9;
  while (trainer.steps() < o.steps) {
    const long previousSteps = trainer.steps();
    const IterationReport r = trainer.iterate();
    wall += r.seconds;
    envWall += r.envSeconds;
    const bool evaluate = r.iteration % o.evalEvery == 0 || trainer.steps() >= o.steps;
    if (evaluate) eval = evaluatePolicy(trainer.policy(), &trainer.observationNormalizer(), *evalEnv, o.evalEpisodes, o.seed);
    const double rate = (trainer.steps() - stepsAtStart) / std::max(1e-9, wall);
    char line[256];
    std::snprintf(line, sizeof line, "%ld,%ld,%d,%.6g,%s,%.6g,%.6g,%.1f,%.3f\n", r.iteration, r.steps, r.episodes, r.meanReturn,
                  evaluate ? std::to_string(eval).c_str() : "", r.policyStd, r.valueLoss, (r.steps - previousSteps) / std::max(1e-9, r.seconds),
                  r.envSeconds / std::max(1e-9, r.seconds));
    log << line << std::flush;
    if (std::isfinite(r.meanReturn)) returns.push_back(r.meanReturn);
    if (r.iteration % o.snapshotEvery == 0 || trainer.steps() >= o.steps) {
      saveCheckpoint(checkpoint.string(), o.env, trainer);
      savePolicy((root / "policy.json").string(), o.env, trainer.policy(), &trainer.observationNormalizer());
      savePolicy((root / "snapshots" / ("policy-" + std::to_string(trainer.steps()) + ".json")).string(), o.env,
                 trainer.policy(), &trainer.observationNormalizer());
    }
    // On a terminal the line redraws in place; in a log, a line every 5 s and at the end.
    const bool tty = isatty(fileno(stderr));
    if (progress && (tty || wall - lastPrint >= 5 || trainer.steps() >= o.steps)) {
      lastPrint = wall;
      const double eta = (o.steps - trainer.steps()) / std::max(1e-9, rate);
      std::fprintf(stderr, "%s%s %s seed %llu: steps %ld/%ld  return %8.1f  eval %8.1f  %6.0f steps/s  ETA %s%s", tty ? "\r" : "", o.env.c_str(),
                   o.algo.c_str(), static_cast<unsigned long long>(o.seed), trainer.steps(), o.steps, r.meanReturn, eval, rate,
                   formatDuration(eta).c_str(), tty ? "   " : "\n");
    }
  }
  if (progress && isatty(fileno(stderr))) std::fprintf(stderr, "\n");
  s.steps = trainer.steps();
  s.finalReturn = meanOfLastFifth(returns);
  s.finalEval = eval;
  s.stepsPerSecond = (trainer.steps() - stepsAtStart) / std::max(1e-9, wall);
  s.envFraction = envWall / std::max(1e-9, wall);
  return s;
}

void addTrainCommand(CLI::App& app, const std::string& assets) {
  auto* cmd = app.add_subcommand("train", "Train a policy: progress line, CSV learning curve, snapshots, resumable");
  static TrainOptions o;
  static std::string out;
  static bool resume = false;
  addTrainOptions(*cmd, o);
  cmd->add_option("--out", out, "Run directory")->required();
  cmd->add_flag("--resume", resume, "Continue the run in --out from its checkpoint (its config.json gives the settings; --steps may extend it)");
  cmd->callback([&assets] {
    TrainOptions run = o;
    const fs::path config = fs::path(out) / "config.json";
    if (resume && fs::exists(config)) {
      const std::string file = config.string();
      const auto doc = JsonField::parseDocument(JsonField::readFile(file), file);
      run = TrainOptions::fromJson(doc, file);
      run.steps = std::max(run.steps, o.steps);
    }
    const TrainSummary s = runTraining(run, out, resume, true, assets);
    std::printf("%s %s seed %llu: %ld steps, final training return %.1f, deterministic eval %.1f, %.0f steps/s, %.0f %% in env steps\n",
                run.env.c_str(), run.algo.c_str(), static_cast<unsigned long long>(run.seed), s.steps, s.finalReturn, s.finalEval,
                s.stepsPerSecond, 100 * s.envFraction);
  });
}

}  // namespace sparring::lab
