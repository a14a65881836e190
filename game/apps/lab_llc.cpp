// `sparring-lab llc`: a low-level controller from exploration data (the LLC paper's
// pre-training stage), with progress.csv, checkpoints and resume.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "controllers/learning/adam.h"
#include "controllers/learning/locomotion_env.h"
#include "controllers/learning/policy_file.h"
#include "controllers/llc/llc.h"
#include "engine/json_fields.h"
#include "game/apps/lab_tools.h"

namespace sparring::lab {

namespace fs = std::filesystem;

namespace {

std::unique_ptr<LocomotionEnv> locomotionEnv(const std::string& env, const std::string& assets, int actionRepeat) {
  EnvOptions o;
  o.actionRepeat = actionRepeat;
  std::unique_ptr<Env> e = makeEnv(env, assets, o);
  auto* loco = dynamic_cast<LocomotionEnv*>(e.get());
  if (!loco) throw std::invalid_argument("an LLC drives the ODE locomotion envs (hopper, walker2d, halfcheetah, humanoid), not '" + env + "'");
  e.release();
  return std::unique_ptr<LocomotionEnv>(loco);
}

std::vector<int> widths(const std::string& text) {
  std::vector<int> out;
  std::stringstream in(text);
  for (std::string part; std::getline(in, part, ',');) {
    int w = 0;
    try {
      w = std::stoi(part);
    } catch (const std::exception&) {
    }
    if (w < 1 || w > 4096) throw std::invalid_argument("--hidden: '" + part + "' is not a layer width (1-4096)");
    out.push_back(w);
  }
  return out;
}

nlohmann::json adamJson(Adam& a) {
  auto vec = [](const Eigen::VectorXd& v) { return std::vector<double>(v.data(), v.data() + v.size()); };
  return {{"steps", a.steps()}, {"m", vec(a.firstMoment())}, {"v", vec(a.secondMoment())}};
}

}  // namespace

void addLlcCommand(CLI::App& app, const std::string& assets) {
  auto* cmd = app.add_subcommand("llc", "Train a low-level controller on exploration data (pre-training): DIR/llc.json, progress.csv, checkpoint.json");
  static std::string env, data, out, hidden = "64,64";
  static LlcPretraining o;
  static int pairs = 200, evalEvery = 2000;
  static bool resume = false;
  cmd->add_option("--env", env, "The env (default: the data's); its observation layout must be the data's");
  cmd->add_option("--data", data, "Exploration file (sparring-lab explore writes it)")->required();
  cmd->add_option("--horizon", o.horizon, "H: target states the LLC looks ahead (1 .. the data's episode length)")->capture_default_str()->check(CLI::Range(1, 10));
  cmd->add_option("--steps", o.steps, "Adam steps of pre-training (the paper's 20000)")->capture_default_str()->check(CLI::Range(1L, 100000000L));
  cmd->add_option("--batch", o.batch, "Minibatch size")->capture_default_str()->check(CLI::Range(1, 100000));
  cmd->add_option("--lr", o.learningRate, "Adam learning rate")->capture_default_str()->check(CLI::Range(1e-8, 1.0));
  cmd->add_option("--hidden", hidden, "Hidden layer widths")->capture_default_str();
  cmd->add_option("--seed", o.seed, "Seed")->capture_default_str();
  cmd->add_option("--eval-pairs", pairs, "Data states the tracking error is measured from")->capture_default_str()->check(CLI::Range(1, 1000000));
  cmd->add_option("--eval-every", evalEvery, "Adam steps between tracking measurements (and checkpoints)")->capture_default_str()->check(CLI::Range(1, 100000000));
  cmd->add_option("--out", out, "Run directory")->required();
  cmd->add_flag("--resume", resume, "Continue the run in --out from its checkpoint");
  cmd->callback([&assets] {
    o.hidden = widths(hidden);
    const ExplorationData d = loadExploration(data);
    if (!env.empty() && env != d.env) throw std::invalid_argument(data + " explores '" + d.env + "', not '" + env + "'");
    auto e = locomotionEnv(d.env, assets, d.actionRepeat);
    if (e->observationNames() != d.observationNames)
      throw AssetError(data, "observation_names", "not the observation layout of this build's '" + d.env + "' (explore it again)");
    const fs::path dir(out), llcFile = dir / "llc.json", checkpointFile = dir / "checkpoint.json", csv = dir / "progress.csv";
    if (!resume && fs::exists(checkpointFile))
      throw std::runtime_error(out + " already holds a run (checkpoint.json); use --resume to continue it or another --out");
    Llc llc = makeLlc(d, o.horizon, o.hidden, o.seed);
    AdamOptions ao;
    ao.learningRate = o.learningRate;
    Adam adam(llc.policy.meanParameters().size(), ao);
    long done = 0;
    if (resume && fs::exists(checkpointFile)) {
      llc = loadLlc(llcFile.string());
      if (llc.horizon != o.horizon) throw std::invalid_argument(out + " holds an LLC of horizon " + std::to_string(llc.horizon) + ", not " + std::to_string(o.horizon));
      const std::string file = checkpointFile.string();
      const auto doc = JsonField::parseDocument(JsonField::readFile(file), file);
      const JsonField f(doc, file, "");
      f.requireFormat("sparring-llc-checkpoint");
      done = f["steps_done"].integer();
      const JsonField a = f["adam"];
      const long n = adam.firstMoment().size();
      adam.steps() = a["steps"].integer();
      const auto m = a["m"].numbers(), v = a["v"].numbers();
      if (static_cast<long>(m.size()) != n || static_cast<long>(v.size()) != n) a.fail("moments of another network");
      adam.firstMoment() = Eigen::Map<const Eigen::VectorXd>(m.data(), n);
      adam.secondMoment() = Eigen::Map<const Eigen::VectorXd>(v.data(), n);
      std::fprintf(stderr, "resuming %s at %ld of %ld steps\n", out.c_str(), done, o.steps);
    }
    fs::create_directories(dir);
    std::ofstream log(csv, done == 0 ? std::ios::trunc : std::ios::app);
    if (done == 0) log << "step,loss,tracking_error\n";
    const auto start = std::chrono::steady_clock::now();
    auto seconds = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
    auto measure = [&](TrackingPolicy p) { return trackingError(llc, *e, d, pairs, o.seed, p); };
    double lastLoss = std::nan(""), tracking = std::nan("");
    const long first = done;
    while (done < o.steps) {
      LlcPretraining chunk = o;
      chunk.steps = std::min(o.steps, (done / evalEvery + 1) * evalEvery);
      pretrainLlc(llc, adam, done, d, chunk, [&](long, double loss) { lastLoss = loss; });
      tracking = measure(TrackingPolicy::Llc);
      char line[128];
      std::snprintf(line, sizeof line, "%ld,%.6g,%.6g\n", done, lastLoss, tracking);
      log << line << std::flush;
      saveLlc(llc, llcFile.string());
      const nlohmann::json checkpoint = {{"format", "sparring-llc-checkpoint"}, {"version", 1}, {"steps_done", done}, {"adam", adamJson(adam)}};
      writeFileAtomically(checkpointFile.string(), checkpoint.dump() + "\n");
      const double rate = (done - first) / std::max(seconds(), 1e-9);
      std::fprintf(stderr, "llc %s H=%d: step %ld/%ld  L1 action error %.4f  tracking error %.4f  %.0f steps/s  ETA %.0fs\n", d.env.c_str(),
                   o.horizon, done, o.steps, lastLoss, tracking, rate, (o.steps - done) / std::max(rate, 1e-9));
    }
    if (!std::isfinite(tracking)) tracking = measure(TrackingPolicy::Llc);
    const double recorded = measure(TrackingPolicy::RecordedActions), rest = measure(TrackingPolicy::HoldRest);
    std::printf("llc %s H=%d (%s data): tracking error %.4f (the data's own actions %.4f, holding the rest pose %.4f) over %d data states; %.0f s -> %s\n",
                d.env.c_str(), o.horizon, d.method.c_str(), tracking, recorded, rest, pairs, seconds(), llcFile.c_str());
  });
}

}  // namespace sparring::lab
