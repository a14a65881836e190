#include "lab/train.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "cli/shared_options.h"
#include "controllers/envs/env_registry.h"
#include "controllers/learning/policy_file.h"
#include "engine/json_fields.h"
#include "lab/train_parameters.h"

namespace sparring::lab {

namespace fs = std::filesystem;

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

namespace {

std::string formatDuration(double s) {
  char buf[32];
  if (s < 60) std::snprintf(buf, sizeof buf, "%.0fs", s);
  else if (s < 3600) std::snprintf(buf, sizeof buf, "%dm%02ds", int(s) / 60, int(s) % 60);
  else std::snprintf(buf, sizeof buf, "%dh%02dm", int(s) / 3600, int(s) % 3600 / 60);
  return buf;
}

const char* const kProgressHeader =
    "iteration,steps,episodes,mean_return,eval_return,policy_std,value_loss,steps_per_s,env_fraction,eval_reward_per_step,"
    "mean_length,ended_by_fall,ended_by_low_reward,ended_by_time_limit,eval_length,eval_falls";

// After a resume, the rows past the checkpoint are replayed: drop them first. A log of
// an older version, with fewer columns, gets the new ones (empty in its old rows).
void keepRowsUpTo(const fs::path& csv, long iteration) {
  std::ifstream in(csv);
  std::string line, kept, padding;
  for (bool header = true; std::getline(in, line); header = false) {
    if (header) {
      const std::string current = kProgressHeader;
      if (line != current && current.rfind(line + ",", 0) == 0)
        for (size_t i = line.size(); i < current.size(); ++i) padding += current[i] == ',' ? "," : "";
      kept += current + "\n";
      continue;
    }
    if (!line.empty() && std::strtol(line.c_str(), nullptr, 10) <= iteration) kept += line + padding + "\n";
  }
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

void TrainRunOptions::set(const std::string& name, const std::string& value) { trainParameter(name).parse(*this, value); }

TrainerOptions TrainRunOptions::trainerConfig() const {
  Algorithm a;
  if (!parseAlgorithm(algo, a)) throw std::invalid_argument("--algo: unknown algorithm '" + algo + "' (ppo, ppo-cma, ppo-cma-m)");
  TrainerOptions c = TrainerOptions::defaults(a);
  if (preset == "sil") {
    if (a != Algorithm::Ppo) throw std::invalid_argument("--preset sil is PPO's settings: use it with --algo ppo");
    c = TrainerOptions::selfImitation();
  } else if (!preset.empty()) {
    throw std::invalid_argument("--preset: unknown preset '" + preset + "' (sil)");
  }
  c.seed = seed;
  c.totalSteps = steps;
  c.threads = threads;
  for (const auto& [name, value] : trainer) trainParameter(name).apply(c, value);
  return c;
}

EnvOptions TrainRunOptions::evaluationEnvOptions() const {
  EnvOptions e = envOptions;
  e.evaluation = true;
  e.pushes = EnvOptions{}.pushes;
  e.maxSteps = EnvOptions{}.maxSteps;
  return e;
}

// Version 2 writes each trainer parameter as the run uses it; version 1 wrote 0 or ""
// for "the algorithm's default", which reads back as not given.
nlohmann::json TrainRunOptions::toJson() const {
  const TrainerOptions config = trainerConfig();
  nlohmann::json j = {{"format", "sparring-train"}, {"version", 2}};
  for (const auto& p : trainParameters()) j[p.json] = p.toJson(*this, config);
  return j;
}

TrainRunOptions TrainRunOptions::fromJson(const nlohmann::json& j, const std::string& file) {
  JsonField f(j, file, "");
  f.requireObject();
  if (f["format"].string() != "sparring-train") f["format"].fail("expected \"sparring-train\"");
  const int version = f["version"].integer();
  if (version != 1 && version != 2) f["version"].fail("unsupported version (this build reads versions 1 and 2)");
  TrainRunOptions o;
  for (const auto& p : trainParameters()) {
    if (!f.has(p.json.c_str())) {
      if (p.inJsonSinceV1) f[p.json.c_str()];  // required: names the missing key
      continue;                                 // older runs: the default
    }
    const JsonField v = f[p.json.c_str()];
    const nlohmann::json& raw = v.raw();
    const bool unset = raw.is_string() ? raw.get<std::string>().empty()
                                       : raw.is_number() && raw.get<double>() < (p.name == "return-lambda" ? 0.0 : 1e-300);
    if (version == 1 && p.ofTrainer && unset) continue;
    p.fromJson(o, v);
  }
  return o;
}

void addTrainOptions(CLI::App& cmd, TrainRunOptions& o) {
  for (const auto& p : trainParameters()) p.addOption(cmd, o, p.help);
}

TrainSummary runTraining(const TrainRunOptions& options, const std::string& dir, bool resume, bool progress, const std::string& assets,
                         Communicator& comm, const std::function<bool()>& stop) {
  const bool root = comm.root();  // writes the run directory and prints
  progress = progress && root;
  TrainRunOptions o = options;
  // The run's files name the reference wherever the run is later resumed or rolled out from.
  for (std::string* file : {&o.envOptions.reference, &o.envOptions.llc})
    if (!file->empty()) *file = fs::absolute(*file).lexically_normal().string();
  const TrainerOptions config = o.trainerConfig();
  const EnvOptions& envOptions = o.envOptions;
  makeEnv(o.env, assets, envOptions);  // an unknown env or a bad reference fails here, before anything is written
  const fs::path runDir(dir), checkpoint = runDir / "checkpoint.json", csv = runDir / "progress.csv";
  if (!resume && fs::exists(checkpoint))
    throw std::runtime_error(dir + " already holds a run (checkpoint.json); use --resume to continue it or another --out");
  Trainer trainer(config, [&] { return makeEnv(o.env, assets, envOptions); }, comm);
  if (resume) {
    if (root && fs::exists(checkpoint)) loadCheckpoint(checkpoint.string(), o.env, trainer);
    trainer.shareFromRoot();
    if (progress && trainer.iteration() > 0)
      std::fprintf(stderr, "resuming %s at %ld steps (iteration %ld)\n", dir.c_str(), trainer.steps(), trainer.iteration());
  }
  std::ofstream log;
  if (root) {
    fs::create_directories(runDir / "snapshots");
    writeFileAtomically((runDir / "config.json").string(), o.toJson().dump(2) + "\n");
    const bool fresh = !fs::exists(csv) || trainer.iteration() == 0;
    if (!fresh) keepRowsUpTo(csv, trainer.iteration());
    log.open(csv, fresh ? std::ios::trunc : std::ios::app);
    if (!log) throw std::runtime_error("cannot write " + csv.string());
    if (fresh) log << kProgressHeader << "\n";
  }
  auto evalEnv = makeEnv(o.env, assets, o.evaluationEnvOptions());
  // Without normalization the policy reads raw observations: evaluate and save it so.
  const RunningNormalizer* normalizer = config.normalizeObservations ? &trainer.observationNormalizer() : nullptr;
  TrainSummary s;
  std::vector<double> returns;
  double wall = 0, envWall = 0;
  long stepsAtStart = trainer.steps();
  double eval = std::nan(""), evalPerStep = std::nan(""), evalLength = std::nan(""), lastPrint = -1e9;
  int evalFalls = 0;
  auto save = [&] {
    saveCheckpoint(checkpoint.string(), o.env, trainer);
    savePolicy((runDir / "policy.json").string(), o.env, trainer.policy(), normalizer, envOptions);
    savePolicy((runDir / "snapshots" / ("policy-" + std::to_string(trainer.steps()) + ".json")).string(), o.env, trainer.policy(),
               normalizer, envOptions);
  };
  bool saved = true;
  while (trainer.steps() < o.steps) {
    if (stop && stop()) {
      if (root && !saved) save();
      break;
    }
    const long previousSteps = trainer.steps();
    const IterationReport r = trainer.iterate();
    wall += r.seconds;
    envWall += r.envSeconds;
    const bool evaluate = root && (r.iteration % o.evalEvery == 0 || trainer.steps() >= o.steps);
    if (evaluate) {
      const Evaluation e = evaluateEpisodes(trainer.policy(), normalizer, *evalEnv, o.evalEpisodes, o.seed);
      eval = e.meanReturn, evalPerStep = e.rewardPerStep(), evalLength = e.meanLength, evalFalls = e.falls;
    }
    const double rate = (trainer.steps() - stepsAtStart) / std::max(1e-9, wall);
    char line[480];
    std::snprintf(line, sizeof line, "%ld,%ld,%d,%.6g,%s,%.6g,%.6g,%.1f,%.3f,%s,%.4g,%.3f,%.3f,%.3f,%s,%s\n", r.iteration, r.steps, r.episodes,
                  r.meanReturn, evaluate ? std::to_string(eval).c_str() : "", r.policyStd, r.valueLoss,
                  (r.steps - previousSteps) / std::max(1e-9, r.seconds), r.envSeconds / std::max(1e-9, r.seconds),
                  evaluate ? std::to_string(evalPerStep).c_str() : "", r.meanLength, r.fellShare, r.lowRewardShare, r.timeLimitShare,
                  evaluate ? std::to_string(evalLength).c_str() : "", evaluate ? std::to_string(evalFalls).c_str() : "");
    if (root) log << line << std::flush;
    if (std::isfinite(r.meanReturn)) returns.push_back(r.meanReturn);
    saved = r.iteration % o.snapshotEvery == 0 || trainer.steps() >= o.steps;
    if (root && saved) save();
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
  s.finalEvalPerStep = evalPerStep;
  s.stepsPerSecond = (trainer.steps() - stepsAtStart) / std::max(1e-9, wall);
  s.envFraction = envWall / std::max(1e-9, wall);
  return s;
}

void addTrainCommand(CLI::App& app, const std::string& assets, Communicator& comm) {
  auto* cmd = app.add_subcommand("train", "Train a policy: progress line, CSV learning curve, snapshots, resumable");
  static TrainRunOptions o;
  static std::string out;
  static bool resume = false;
  addTrainOptions(*cmd, o);
  cli::addOut(*cmd, out, "Run directory");
  cli::addResume(*cmd, resume, "Continue the run in --out from its checkpoint (its config.json gives the settings; --steps may extend it)");
  cmd->callback([&assets, &comm] {
    TrainRunOptions run = o;
    const std::string file = (fs::path(out) / "config.json").string();
    std::string config;  // rank 0's, so every rank of a job runs the same settings
    if (resume && comm.root() && fs::exists(file)) config = JsonField::readFile(file);
    comm.broadcast(config);
    if (!config.empty()) {
      run = TrainRunOptions::fromJson(JsonField::parseDocument(config, file), file);
      run.steps = std::max(run.steps, o.steps);
    }
    if (comm.size() > 1 && comm.root())
      std::fprintf(stderr, "train: data-parallel over %d ranks, %d envs each\n", comm.size(), run.trainerConfig().envs / comm.size());
    const TrainSummary s = runTraining(run, out, resume, true, assets, comm);
    if (comm.root()) std::printf("%s %s seed %llu: %ld steps, final training return %.1f, deterministic eval %.1f (%.3f per step), %.0f steps/s, "
                "%.0f %% in env steps\n",
                run.env.c_str(), run.algo.c_str(), static_cast<unsigned long long>(run.seed), s.steps, s.finalReturn, s.finalEval,
                s.finalEvalPerStep, s.stepsPerSecond, 100 * s.envFraction);
  });
}

}  // namespace sparring::lab
