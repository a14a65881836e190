// `sparring-lab llc`: a low-level controller from exploration data, as the LLC paper
// trains one: supervised pre-training, then its RL stage, for each horizon 1..H in turn
// (the RL stage of horizon h needs the trained LLCs h-1 .. 1, which act its later steps).
// progress.csv, checkpoints after every measurement and iteration, --resume.
//
// Files in DIR: llc.json (horizon H), llc-h1.json .. for the lower horizons, the RL
// stage's best snapshot by mean Q (pre-training alone: the last state); training.json,
// the network being trained; checkpoint.json, where the run is.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli/shared_options.h"
#include "controllers/envs/env_registry.h"
#include "controllers/learning/adam.h"
#include "controllers/learning/locomotion_env.h"
#include "controllers/learning/policy_file.h"
#include "controllers/learning/policy_json.h"
#include "controllers/llc/llc.h"
#include "controllers/llc/llc_reinforcement.h"
#include "engine/json_fields.h"
#include "lab/tools.h"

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

// Where a run stands: the horizon in training, its phase and progress.
struct Checkpoint {
  int horizon = 1;
  std::string phase = "pretrain";  // or "rl"
  long steps = 0, iterations = 0;
  double bestQ = -INFINITY;
};

}  // namespace

void addLlcCommand(CLI::App& app, const std::string& assets) {
  auto* cmd = app.add_subcommand(
      "llc", "Train low-level controllers on exploration data (pre-training, then RL, for horizons 1..H): DIR/llc.json, progress.csv, checkpoint.json");
  static std::string env, data, out, hidden = "64,64";
  static LlcPretraining o;
  static LlcReinforcement rl;
  static long rlIterations = 30;
  static int pairs = 200, evalEvery = 2000;
  static bool resume = false;
  cmd->add_option("--env", env, "The env (default: the data's); its observation layout must be the data's");
  cmd->add_option("--data", data, "Exploration file (sparring-lab explore writes it)")->required();
  cmd->add_option("--horizon", o.horizon, "H: target states the LLC looks ahead (1 .. the data's episode length)")->capture_default_str()->check(CLI::Range(1, 10));
  cmd->add_option("--steps", o.steps, "Adam steps of pre-training per horizon (the paper's 20000)")->capture_default_str()->check(CLI::Range(1L, 100000000L));
  cmd->add_option("--batch", o.batch, "Minibatch size (pre-training and RL)")->capture_default_str()->check(CLI::Range(1, 100000));
  cmd->add_option("--lr", o.learningRate, "Adam learning rate (pre-training and RL)")->capture_default_str()->check(CLI::Range(1e-8, 1.0));
  cmd->add_option("--hidden", hidden, "Hidden layer widths")->capture_default_str();
  cmd->add_option("--rl-iterations", rlIterations,
                  "RL iterations per horizon after pre-training (the paper's 500; 0: pre-train horizon H only)")
      ->capture_default_str()
      ->check(CLI::Range(0L, 1000000L));
  cmd->add_option("--rl-samples", rl.samples, "RL: simulated attempts per iteration (4 per start and targets)")->capture_default_str()->check(CLI::Range(4, 10000000));
  cmd->add_option("--rl-updates", rl.updates, "RL: Adam minibatches per iteration")->capture_default_str()->check(CLI::Range(0, 1000000));
  cmd->add_option("--kl", rl.klWeight, "RL: weight of the KL penalty to the collecting policy")->capture_default_str()->check(CLI::Range(0.0, 1e6));
  cli::addThreads(*cmd, rl.threads, "RL: simulation threads");
  cli::addSeed(*cmd, o.seed, "Seed");
  cmd->add_option("--eval-pairs", pairs, "Data states the tracking error is measured from")->capture_default_str()->check(CLI::Range(1, 1000000));
  cmd->add_option("--eval-every", evalEvery, "Pre-training: Adam steps between tracking measurements (and checkpoints)")->capture_default_str()->check(CLI::Range(1, 100000000));
  cli::addOut(*cmd, out, "Run directory");
  cli::addResume(*cmd, resume, "Continue the run in --out from its checkpoint");
  cmd->callback([&assets] {
    o.hidden = parseWidths(hidden);
    rl.batch = o.batch, rl.learningRate = o.learningRate, rl.seed = o.seed;
    if (rl.samples % rl.repeats != 0) throw std::invalid_argument("--rl-samples must be a multiple of " + std::to_string(rl.repeats));
    const ExplorationData d = loadExploration(data);
    if (!env.empty() && env != d.env) throw std::invalid_argument(data + " explores '" + d.env + "', not '" + env + "'");
    auto e = locomotionEnv(d.env, assets, d.actionRepeat);
    if (e->observationNames() != d.observationNames)
      throw AssetError(data, "observation_names", "not the observation layout of this build's '" + d.env + "' (explore it again)");
    if (o.horizon > d.stepsPerEpisode)
      throw std::invalid_argument("--horizon " + std::to_string(o.horizon) + ": the data's episodes have " + std::to_string(d.stepsPerEpisode) + " steps");
    const fs::path dir(out), checkpointFile = dir / "checkpoint.json", trainingFile = dir / "training.json", csv = dir / "progress.csv";
    auto llcFile = [&](int h) { return (dir / (h == o.horizon ? std::string("llc.json") : "llc-h" + std::to_string(h) + ".json")).string(); };
    if (!resume && fs::exists(checkpointFile))
      throw std::runtime_error(out + " already holds a run (checkpoint.json); use --resume to continue it or another --out");
    const bool withRl = rlIterations > 0;
    const int firstHorizon = withRl ? 1 : o.horizon;

    Checkpoint at{firstHorizon};
    nlohmann::json savedAdam;
    if (resume && fs::exists(checkpointFile)) {
      const std::string file = checkpointFile.string();
      const auto doc = JsonField::parseDocument(JsonField::readFile(file), file);
      const JsonField f(doc, file, "");
      f.requireFormat("sparring-llc-checkpoint", 2);
      at.horizon = f["horizon"].integer(), at.phase = f["phase"].string();
      at.steps = f["steps_done"].integer(), at.iterations = f["iterations_done"].integer();
      at.bestQ = f.has("best_q") ? f["best_q"].number() : -INFINITY;
      if (f["target_horizon"].integer() != o.horizon || f["rl"].boolean() != withRl)
        throw std::invalid_argument(out + " trains horizon " + std::to_string(f["target_horizon"].integer()) + (f["rl"].boolean() ? " with" : " without") +
                                    " RL; resume it with the same --horizon and --rl-iterations (0 or not)");
      if (at.phase != "pretrain" && at.phase != "rl") f["phase"].fail("must be pretrain or rl");
      savedAdam = doc["adam"];
      std::fprintf(stderr, "resuming %s at horizon %d, %s, %ld steps and %ld iterations done\n", out.c_str(), at.horizon, at.phase.c_str(),
                   at.steps, at.iterations);
    }
    fs::create_directories(dir);
    const bool fresh = at.horizon == firstHorizon && at.phase == "pretrain" && at.steps == 0;
    std::ofstream log(csv, fresh ? std::ios::trunc : std::ios::app);
    if (fresh) log << "horizon,phase,step,loss,mean_q,tracking_error\n";
    const auto start = std::chrono::steady_clock::now();
    auto seconds = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
    auto row = [&](int h, const char* phase, long step, double loss, double q, double tracking) {
      char line[192];
      std::snprintf(line, sizeof line, "%d,%s,%ld,%.6g,%.6g,%.6g\n", h, phase, step, loss, q, tracking);
      log << line << std::flush;
    };

    std::deque<Llc> trained;  // horizons firstHorizon.. done so far (stable addresses for the children)
    double tracking = std::nan("");
    for (int h = firstHorizon; h <= o.horizon; ++h) {
      if (h < at.horizon) {  // finished before the resume
        trained.push_back(loadLlc(llcFile(h)));
        continue;
      }
      const bool resumed = h == at.horizon && (at.phase == "rl" || at.steps > 0);  // else this horizon starts afresh
      Llc llc = resumed ? loadLlc(trainingFile.string()) : makeLlc(d, h, o.hidden, mixSeed(o.seed, static_cast<uint64_t>(h)));
      if (llc.horizon != h) throw std::invalid_argument(trainingFile.string() + " holds an LLC of horizon " + std::to_string(llc.horizon) + ", not " + std::to_string(h));
      auto measure = [&](TrackingPolicy p) { return trackingError(llc, *e, d, pairs, o.seed, p); };
      auto checkpoint = [&](const Checkpoint& c, const nlohmann::json& adam) {
        saveLlc(llc, trainingFile.string());
        const nlohmann::json j{{"format", "sparring-llc-checkpoint"}, {"version", 2}, {"target_horizon", o.horizon}, {"rl", withRl},
                                  {"horizon", c.horizon}, {"phase", c.phase}, {"steps_done", c.steps}, {"iterations_done", c.iterations},
                                  {"adam", adam}};
        nlohmann::json k = j;
        if (std::isfinite(c.bestQ)) k["best_q"] = c.bestQ;
        writeFileAtomically(checkpointFile.string(), k.dump() + "\n");
      };
      Checkpoint now{h};
      if (resumed) now = at;

      if (now.phase == "pretrain") {
        AdamOptions ao;
        ao.learningRate = o.learningRate;
        Adam adam(llc.policy.meanParameters().size(), ao);
        if (resumed && savedAdam.is_object()) readAdam(JsonField(savedAdam, checkpointFile.string(), "adam"), adam);
        double lastLoss = std::nan("");
        const long first = now.steps;
        const double began = seconds();
        while (now.steps < o.steps) {
          LlcPretraining chunk = o;
          chunk.horizon = h;
          chunk.steps = std::min(o.steps, (now.steps / evalEvery + 1) * evalEvery);
          pretrainLlc(llc, adam, now.steps, d, chunk, [&](long, double loss) { lastLoss = loss; });
          tracking = measure(TrackingPolicy::Llc);
          row(h, "pretrain", now.steps, lastLoss, std::nan(""), tracking);
          saveLlc(llc, llcFile(h));
          checkpoint(now, adamJson(adam));
          const double rate = (now.steps - first) / std::max(seconds() - began, 1e-9);
          std::fprintf(stderr, "llc %s H=%d pre-training: step %ld/%ld  L1 action error %.4f  tracking error %.4f  %.0f steps/s  ETA %.0fs\n",
                       d.env.c_str(), h, now.steps, o.steps, lastLoss, tracking, rate, (o.steps - now.steps) / std::max(rate, 1e-9));
        }
        if (withRl) {
          now.phase = "rl", now.iterations = 0, now.bestQ = -INFINITY;
          checkpoint(now, nlohmann::json());
        }
      }
      if (withRl) {
        std::vector<const Llc*> children;  // horizons h-1 .. 1
        for (int c = h - 1; c >= 1; --c) children.push_back(&trained[static_cast<size_t>(c - 1)]);
        LlcReinforcer reinforcer(llc, children, d, [&] { return locomotionEnv(d.env, assets, d.actionRepeat); }, rl);
        if (resumed && at.phase == "rl" && savedAdam.is_object() && savedAdam.contains("mean")) {
          readAdam(JsonField(savedAdam["mean"], checkpointFile.string(), "adam.mean"), reinforcer.meanAdam());
          readAdam(JsonField(savedAdam["std"], checkpointFile.string(), "adam.std"), reinforcer.stdAdam());
        }
        const double began = seconds();
        const long first = now.iterations;
        for (; now.iterations < rlIterations;) {
          const Llc collecting = llc;  // mean Q measures the policy that collected the attempts
          const LlcIteration it = reinforcer.iterate(now.iterations);
          ++now.iterations;
          const bool best = it.meanQ > now.bestQ;
          if (best) {
            now.bestQ = it.meanQ;
            saveLlc(collecting, llcFile(h));
          }
          tracking = measure(TrackingPolicy::Llc);
          row(h, "rl", now.iterations, it.loss, it.meanQ, tracking);
          checkpoint(now, {{"mean", adamJson(reinforcer.meanAdam())}, {"std", adamJson(reinforcer.stdAdam())}});
          const double per = (seconds() - began) / static_cast<double>(now.iterations - first);
          std::fprintf(stderr, "llc %s H=%d RL: iteration %ld/%ld  mean Q %.4f%s  action sd %.3f  tracking error %.4f  %.1f s/iteration  ETA %.0fs\n",
                       d.env.c_str(), h, now.iterations, rlIterations, it.meanQ, best ? " (best)" : "", it.meanStd, tracking, per,
                       per * static_cast<double>(rlIterations - now.iterations));
        }
        llc = loadLlc(llcFile(h));  // the best snapshot is the result
      }
      trained.push_back(llc);
      if (h < o.horizon) checkpoint(Checkpoint{h + 1}, nlohmann::json());
    }
    const Llc& result = trained.back();
    auto measure = [&](TrackingPolicy p) { return trackingError(result, *e, d, pairs, o.seed, p); };
    tracking = measure(TrackingPolicy::Llc);
    const double recorded = measure(TrackingPolicy::RecordedActions), rest = measure(TrackingPolicy::HoldRest);
    std::printf("llc %s H=%d (%s data): tracking error %.4f (the data's own actions %.4f, holding the rest pose %.4f) over %d data states; %.0f s -> %s\n",
                d.env.c_str(), o.horizon, d.method.c_str(), tracking, recorded, rest, pairs, seconds(), llcFile(o.horizon).c_str());
  });
}

}  // namespace sparring::lab
