#include "lab/tools.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <iostream>
#include <mutex>
#include <optional>
#include <random>
#include <sstream>
#include <thread>

#include "cli/shared_options.h"
#include "controllers/envs/env_registry.h"
#include "controllers/learning/mpi_job.h"
#include "controllers/learning/policy_file.h"
#include "controllers/learning/vector_env.h"
#include "lab/csv.h"
#include "lab/train.h"
#include "lab/train_parameters.h"

namespace sparring::lab {

namespace fs = std::filesystem;

namespace {

// A run's score: the mean training return over the last 20 % of its iterations.
double runScore(const fs::path& dir) { return meanOfLastFifth(csvColumn(dir / "progress.csv", "mean_return")); }

struct GridParameter {
  std::string name;
  std::vector<std::string> values;
};

// One grid axis's value, checked as the CLI option would check it.
void setParameter(TrainRunOptions& o, const std::string& name, const std::string& value) {
  const TrainParameter* p = nullptr;
  try {
    p = &trainParameter(name);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("--vary: ") + e.what());
  }
  if (!p->sweepable)
    throw std::invalid_argument("--vary: '" + name + "' is not a grid axis (" + sweepableParameterNames() + ")");
  p->parse(o, value);
}

struct GridRun {
  std::string env, config;  // config: "ppo-cma-m iteration-steps=2000 history=9"
  TrainRunOptions options;
  fs::path dir;
  double score = std::nan("");
};

}  // namespace

void addGridCommand(CLI::App& app, const std::string& assets, Communicator& comm) {
  auto* cmd = app.add_subcommand("grid", "Configurations x seeds: normalized scores (1 = best observed per env), as the PPO-CMA paper's figure 3.8");
  static TrainRunOptions base;
  static std::string envList = "pendulum", algoList = "ppo,ppo-cma-m", out;
  static std::vector<std::string> vary;
  static int seeds = 3, jobs = 2;
  addTrainOptions(*cmd, base);
  cmd->remove_option(cmd->get_option("--env"));
  cmd->remove_option(cmd->get_option("--algo"));
  cmd->add_option("--env", envList, "Environments, comma separated")->capture_default_str();
  cmd->add_option("--algo", algoList, "Algorithms, comma separated (ppo, ppo-cma, ppo-cma-m)")->capture_default_str();
  cmd->add_option("--vary", vary, "NAME=V1,V2,...: a grid axis (" + sweepableParameterNames() + "); repeatable");
  cmd->add_option("--seeds", seeds, "Seeds per configuration (1..K)")->capture_default_str()->check(CLI::Range(1, 1000));
  cmd->add_option("--jobs", jobs, "Runs in parallel")->capture_default_str()->check(CLI::Range(1, 64));
  cli::addOut(*cmd, out, "Grid directory (finished runs in it are reused)");
  cmd->callback([&assets, &comm] {
    std::vector<GridParameter> axes;
    for (const auto& v : vary) {
      const auto eq = v.find('=');
      if (eq == std::string::npos || eq == 0 || eq + 1 == v.size()) throw std::invalid_argument("--vary: expected NAME=V1,V2 (got '" + v + "')");
      axes.push_back({v.substr(0, eq), splitFields(v.substr(eq + 1), ',')});
      TrainRunOptions probe;
      for (const auto& value : axes.back().values) setParameter(probe, axes.back().name, value);  // validate early
    }
    std::vector<GridRun> runs;
    for (const auto& env : splitFields(envList, ',')) {
      for (const auto& algo : splitFields(algoList, ',')) {
        Algorithm a;
        if (!parseAlgorithm(algo, a)) throw std::invalid_argument("--algo: unknown algorithm '" + algo + "'");
        std::vector<const GridParameter*> used;
        for (const auto& ax : axes)
          if (trainParameter(ax.name).appliesTo(algo)) used.push_back(&ax);
        std::vector<size_t> pick(used.size(), 0);
        for (;;) {
          TrainRunOptions o = base;
          o.env = env;
          o.algo = algo;
          o.threads = 1;
          std::string config = algo, name = algo;
          for (size_t i = 0; i < used.size(); ++i) {
            setParameter(o, used[i]->name, used[i]->values[pick[i]]);
            config += " " + used[i]->name + "=" + used[i]->values[pick[i]];
            name += "_" + used[i]->name + "-" + used[i]->values[pick[i]];
          }
          for (int s = 1; s <= seeds; ++s) {
            GridRun r{env, config, o, fs::path(out) / env / name / ("seed-" + std::to_string(s))};
            r.options.seed = static_cast<uint64_t>(s);
            runs.push_back(r);
          }
          size_t i = 0;
          while (i < pick.size() && ++pick[i] == used[i]->values.size()) pick[i++] = 0;
          if (i == pick.size()) break;
        }
      }
    }
    const size_t ranks = comm.size(), rank = comm.rank();
    if (ranks > 1) std::fprintf(stderr, "grid: rank %zu of %zu: runs %zu, %zu, ... of %zu (%d in parallel) into %s\n", rank, ranks, rank + 1,
                                rank + ranks + 1, runs.size(), jobs, out.c_str());
    else std::fprintf(stderr, "grid: %zu runs (%d in parallel) into %s\n", runs.size(), jobs, out.c_str());
    std::atomic<size_t> next{0}, done{0};
    std::mutex printing;
    std::vector<std::string> errors;
    auto worker = [&] {
      // This rank's runs: every ranks-th one.
      for (size_t k; (k = rank + ranks * next++) < runs.size();) {
        GridRun& r = runs[k];
        try {
          runTraining(r.options, r.dir.string(), /*resume=*/true, /*progress=*/false, assets);
          r.score = runScore(r.dir);
        } catch (const std::exception& e) {
          std::lock_guard lock(printing);
          errors.push_back(r.dir.string() + ": " + e.what());
        }
        std::lock_guard lock(printing);
        std::fprintf(stderr, "[%zu/%zu] %s %s seed %llu: score %.1f\n", ++done, (runs.size() + ranks - 1 - rank) / ranks, r.env.c_str(), r.config.c_str(),
                     static_cast<unsigned long long>(r.options.seed), r.score);
      }
    };
    std::vector<std::thread> pool;
    for (int j = 0; j < jobs; ++j) pool.emplace_back(worker);
    for (auto& t : pool) t.join();
    // Every rank's runs are done (and their files written) before rank 0 reads them.
    double failed = static_cast<double>(errors.size());
    comm.sum(&failed, 1);
    for (const auto& e : errors) std::fprintf(stderr, "grid: failed: %s\n", e.c_str());
    if (!comm.root()) return;  // rank 0 reports the failures with the tables
    if (ranks > 1)
      for (auto& r : runs) {
        try {
          r.score = runScore(r.dir);
        } catch (const std::exception&) {
          r.score = std::nan("");  // a failed run, reported by its rank
        }
      }
    // Mean score per (config, env), normalized per env: 1 = best observed, 0 = worst.
    std::map<std::string, std::map<std::string, std::vector<double>>> scores;  // config -> env -> seeds
    std::vector<std::string> envs = splitFields(envList, ','), configs;
    std::ofstream csv(fs::path(out) / "grid.csv");
    csv << "env,config,seed,score\n";
    for (const auto& r : runs) {
      if (std::find(configs.begin(), configs.end(), r.config) == configs.end()) configs.push_back(r.config);
      if (std::isfinite(r.score)) scores[r.config][r.env].push_back(r.score);
      csv << r.env << "," << r.config << "," << r.options.seed << "," << r.score << "\n";
    }
    std::map<std::string, std::map<std::string, double>> meanScore;
    std::map<std::string, std::pair<double, double>> range;
    for (const auto& env : envs) {
      double lo = INFINITY, hi = -INFINITY;
      for (const auto& c : configs) {
        const auto& v = scores[c][env];
        if (v.empty()) continue;
        double m = 0;
        for (double x : v) m += x;
        m /= v.size();
        meanScore[c][env] = m;
        lo = std::min(lo, m), hi = std::max(hi, m);
      }
      range[env] = {lo, hi};
    }
    std::ostringstream table;
    table << "| configuration |";
    for (const auto& env : envs) table << " " << env << " |";
    table << " mean |\n| --- |";
    for (size_t i = 0; i <= envs.size(); ++i) table << " --- |";
    table << "\n";
    for (const auto& c : configs) {
      table << "| " << c << " |";
      double sum = 0;
      int n = 0;
      for (const auto& env : envs) {
        char cell[64] = " - |";
        if (meanScore[c].count(env)) {
          const auto [lo, hi] = range[env];
          const double norm = hi > lo ? (meanScore[c][env] - lo) / (hi - lo) : 1.0;
          std::snprintf(cell, sizeof cell, " %.2f (%.0f) |", norm, meanScore[c][env]);
          sum += norm, ++n;
        }
        table << cell;
      }
      char cell[32];
      std::snprintf(cell, sizeof cell, " %.2f |\n", n ? sum / n : std::nan(""));
      table << cell;
    }
    std::ofstream(fs::path(out) / "grid.md") << table.str();
    std::printf("Normalized score (mean raw return over seeds in brackets); 1 = best configuration observed per env:\n%s",
                table.str().c_str());
    if (failed > 0) throw JobFinishedError(std::to_string(int(failed)) + " runs failed");
  });
}

void addRolloutCommand(CLI::App& app, const std::string& assets) {
  auto* cmd = app.add_subcommand("rollout", "Run one episode with a policy (or recorded actions) and write, per step, the observation, action and reward and the state after it, as CSV");
  static std::string env, policyFile, actionsFile, out;
  static uint64_t seed = 1;
  static bool stochastic = false;
  static double seconds = 0;
  static int startFrame = -1;
  static std::string pushes = "off", task;
  static int actionRepeat = 0;
  cmd->add_option("--env", env, "Environment (default: the policy's)");
  cmd->add_option("--task", task, "The env's task (default: the policy's, else the env's reward): walk, run, walkbwd, balance, standup");
  cmd->add_option("--action-repeat", actionRepeat, "ODE locomotion envs: env steps per action (default: the policy's)")->check(CLI::Range(1, 1000));
  auto* p = cmd->add_option("--policy", policyFile, "Policy file (sparring-lab train writes DIR/policy.json)");
  auto* a = cmd->add_option("--actions", actionsFile, "CSV of actions, one row per step (a header row is skipped)");
  p->excludes(a);
  cli::addSeed(*cmd, seed, "Episode seed");
  cmd->add_flag("--stochastic", stochastic, "Sample actions from the policy (default: its mean)");
  cli::addOut(*cmd, out, "CSV file to write (default: stdout)", false);
  cmd->add_option("--seconds", seconds, "Episode length in simulated seconds (default: the env's time limit)")
      ->check(CLI::Range(1e-3, 1e6));
  cmd->add_option("--start-frame", startFrame, "imitate: start at this cycle frame (default: a random one, from --seed)")
      ->check(CLI::Range(0, 1000000));
  cmd->add_option("--pushes", pushes, "imitate: random pushes during the episode: off, on (200-500 N every 60-150 steps) or FMIN:FMAX:IMIN:IMAX")
      ->capture_default_str();
  cmd->callback([&assets] {
    if (policyFile.empty() && actionsFile.empty()) throw std::invalid_argument("rollout needs --policy FILE or --actions FILE");
    std::optional<PolicyFile> policy;
    if (!policyFile.empty()) {
      policy = loadPolicy(policyFile);
      if (!env.empty() && env != policy->env)
        throw std::invalid_argument(policyFile + " was trained on '" + policy->env + "', not '" + env + "'");
      env = policy->env;
    }
    if (env.empty()) throw std::invalid_argument("rollout --actions needs --env");
    // An evaluation episode: no curriculum, no early end on a low reward.
    EnvOptions options = policy ? policy->envOptions : EnvOptions{};
    options.evaluation = true;
    options.startFrame = startFrame;
    options.pushes = pushes;
    if (!task.empty()) options.task = task;
    if (actionRepeat > 0) options.actionRepeat = actionRepeat;
    if (startFrame >= 0 && env != "imitate") throw std::invalid_argument("--start-frame is for env 'imitate', not '" + env + "'");
    if (seconds > 0) {
      const double dt = makeEnv(env, assets, options)->spec().stepSeconds;
      if (dt <= 0) throw std::invalid_argument("--seconds is for the physics envs; env '" + env + "' keeps its own episode length");
      options.maxSteps = stepsIn(seconds, dt);
    }
    auto e = makeEnv(env, assets, options);
    const EnvSpec& spec = e->spec();
    if (policy && (policy->policy.observations() != spec.observations || policy->policy.actions() != spec.actions))
      throw std::invalid_argument(policyFile + " does not fit env '" + env + "' (observation or action size)");
    std::vector<Eigen::VectorXd> actions;
    if (!actionsFile.empty()) {
      std::ifstream in(actionsFile);
      if (!in) throw std::runtime_error("cannot read " + actionsFile);
      std::string line;
      for (int row = 1; std::getline(in, line); ++row) {
        if (line.empty()) continue;
        auto cells = splitFields(line, ',');
        Eigen::VectorXd act(spec.actions);
        bool numeric = static_cast<int>(cells.size()) == spec.actions;
        for (int i = 0; numeric && i < spec.actions; ++i) {
          char* end = nullptr;
          act[i] = std::strtod(cells[i].c_str(), &end);
          numeric = end && *end == 0 && std::isfinite(act[i]);
        }
        if (!numeric) {
          if (row == 1 && actions.empty()) continue;  // a header
          throw std::invalid_argument(actionsFile + ":" + std::to_string(row) + ": expected " + std::to_string(spec.actions) + " numbers");
        }
        actions.push_back(act);
      }
    }
    std::ofstream file;
    if (!out.empty()) {
      file.open(out);
      if (!file) throw std::runtime_error("cannot write " + out);
    }
    std::ostream& o = out.empty() ? std::cout : file;
    o << std::setprecision(17);  // every double exactly: a rollout can be replayed and compared bit for bit
    o << "step";
    for (const auto& n : e->stateNames()) o << "," << n;
    for (int i = 0; i < spec.observations; ++i) o << ",obs_" << i;
    for (int i = 0; i < spec.actions; ++i) o << ",action_" << i;
    o << ",reward,terminated,truncated\n";
    Eigen::VectorXd obs(spec.observations), x(spec.observations), mean(spec.actions), logStd(spec.actions), act(spec.actions);
    e->reset(seed, obs);
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> normal(0, 1);
    double total = 0;
    int steps = 0;
    for (;; ++steps) {
      if (policy) {
        if (policy->normalized) policy->normalizer.normalize(obs, x);
        else x = obs;
        policy->policy.infer(x, mean, logStd);
        act = mean;
        if (stochastic)
          for (int i = 0; i < spec.actions; ++i) act[i] += std::exp(logStd[i]) * normal(rng);
      } else {
        if (steps >= static_cast<int>(actions.size())) break;
        act = actions[steps];
      }
      const Eigen::VectorXd before = obs;
      const StepResult r = e->step(act, obs);
      const auto state = e->state();  // where the step led: a fall shows in the row that ended the episode
      total += r.reward;
      o << steps;
      for (double s : state) o << "," << s;
      for (int i = 0; i < spec.observations; ++i) o << "," << before[i];
      for (int i = 0; i < spec.actions; ++i) o << "," << act[i];
      o << "," << r.reward << "," << r.terminated << "," << r.truncated << "\n";
      if (r.done()) {
        ++steps;
        break;
      }
    }
    std::fprintf(stderr, "rollout %s: %d steps, return %.2f, %.3f per step\n", env.c_str(), steps, total, total / std::max(1, steps));
  });
}

}  // namespace sparring::lab
