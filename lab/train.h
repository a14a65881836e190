#pragma once
// `sparring-lab train`: one training run into a directory (config.json, progress.csv,
// policy.json, snapshots/, checkpoint.json), resumable. Shared with `grid`.
#include "controllers/learning/communicator.h"
#include <CLI/CLI.hpp>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "controllers/learning/env.h"
#include "controllers/learning/trainer.h"

namespace sparring::lab {

// What a run is asked for. The trainer's settings are not mirrored here: a run names
// the algorithm (and preset) whose defaults it starts from, and keeps the values it was
// given (trainer, by train_parameters.h's names); trainerConfig() applies them. The env's
// options are EnvOptions itself, its defaults written there.
struct TrainRunOptions {
  std::string env = "pendulum";
  std::string algo = "ppo";
  std::string preset;               // "sil": Publication II's PPO settings instead of the algorithm's defaults
  long steps = 200000;
  uint64_t seed = 1;
  int threads = 1;
  int evalEvery = 5, evalEpisodes = 10;
  int snapshotEvery = 10;           // iterations
  std::map<std::string, std::string> trainer;  // --NAME value, checked, for the trainer's parameters
  EnvOptions envOptions;            // the training env's; evaluations differ as evaluationEnvOptions() says

  // A parameter by its CLI name, checked as the option is; throws std::invalid_argument naming it.
  void set(const std::string& name, const std::string& value);
  TrainerOptions trainerConfig() const;  // the algorithm's (or preset's) defaults with the given values
  EnvOptions evaluationEnvOptions() const;  // unpushed, no curriculum, the env's own time limit
  nlohmann::json toJson() const;    // config.json: every parameter as the run uses it
  static TrainRunOptions fromJson(const nlohmann::json& j, const std::string& file);
};

struct TrainSummary {
  long steps = 0;
  double finalReturn = 0;   // mean training return over the last 20 % of the iterations
  double finalEval = 0;     // the last deterministic evaluation
  double finalEvalPerStep = 0;  // its reward per step
  double stepsPerSecond = 0, envFraction = 0;
};

// A run's score: the mean of the finite values in the last 20 % of a learning curve
// (at least one value); NaN if there are none.
double meanOfLastFifth(std::vector<double> values);

void addTrainOptions(CLI::App& cmd, TrainRunOptions& o);
// Runs (or resumes) into dir. progress: print a progress line per iteration. With
// several ranks (comm) the run is data-parallel and rank 0 alone writes and prints.
// stop: asked before each iteration; true ends the run there (its files saved).
TrainSummary runTraining(const TrainRunOptions& o, const std::string& dir, bool resume, bool progress, const std::string& assets,
                         Communicator& comm = singleProcess(), const std::function<bool()>& stop = {});

void addTrainCommand(CLI::App& app, const std::string& assets, Communicator& comm);

}  // namespace sparring::lab
