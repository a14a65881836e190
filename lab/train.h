#pragma once
// `sparring-lab train`: one training run into a directory (config.json, progress.csv,
// policy.json, snapshots/, checkpoint.json), resumable. Shared with `grid`.
#include "controllers/learning/communicator.h"
#include <CLI/CLI.hpp>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "controllers/learning/env.h"
#include "controllers/learning/trainer.h"

namespace sparring::lab {

struct TrainOptions {
  std::string env = "pendulum";
  std::string algo = "ppo";
  std::string preset;               // "sil": Publication II's PPO settings instead of the algorithm's defaults
  long steps = 200000;
  uint64_t seed = 1;
  int envs = 0, threads = 1;        // 0: the algorithm's default
  int iterationSteps = 0;           // N
  int history = 0;                  // H (PPO-CMA)
  double clip = 0;                  // epsilon (PPO)
  double learningRate = 0, gamma = 0, lambda = 0;
  std::string criticLoss;           // "l1" or "l2" ("": the algorithm's default)
  double returnLambda = -1;         // lambda of the critic's targets (< 0: the default)
  std::string observationScaling;   // "running" or "shrinking" ("": running)
  int epochs = 0, minibatch = 0, updateSteps = 0;
  std::string hidden;               // e.g. "64,64"
  double initStd = 0;               // initial policy std in half action ranges (0: 0.5)
  int evalEvery = 5, evalEpisodes = 10;
  int snapshotEvery = 10;           // iterations
  // env imitate: whose gait, which cycle file, and when a low step reward ends an episode.
  std::string character, reference;
  std::string termination = "curriculum";
  long terminationIterations = 5000;
  std::string pushes = "off";       // imitate: random pushes while training (off, on, FMIN:FMAX:IMIN:IMAX)
  int pushGrace = 0;                // imitate: steps after a push in which a low step reward ends no episode
  int actionRepeat = 0;             // ODE locomotion envs: env steps per action (0: 1)
  std::string task;                 // pendulum: thesis; ODE locomotion envs: walk, run, walkbwd, balance, standup
  std::string llc;                  // ODE locomotion envs: act through this LLC file (targets as actions)
  // The update and the policy's noise.
  std::string precision = "single";  // the update's arithmetic: single or double
  long annealIterations = 0;        // > 0: lr and clip fall by max(1 - iteration / K, 1e-3), as released (0: lr over --steps)
  std::string policyStd = "learned";  // learned or fixed (at --init-std)
  std::string normalizeObservations;  // on or off ("": the algorithm's or preset's choice)
  // imitate: episodes, observations, actions and the task term.
  int maxSteps = 0;                 // the training time limit (0: the env's own, imitate 100)
  int maxStepsStart = 0;            // > 0: the limit grows from this over --max-steps-iterations
  long maxStepsIterations = 0;
  std::string observation = "released";
  std::string actions = "target";   // imitate: target (absolute, as released) or residual
  double residualScale = 0.5;
  std::string taskSpeed;            // imitate: "" (1 m/s), reference (the cycle's), or m/s

  TrainerConfig trainerConfig() const;  // the algorithm's defaults with these overrides
  EnvOptions envOptions(bool evaluation) const;
  nlohmann::json toJson() const;
  static TrainOptions fromJson(const nlohmann::json& j, const std::string& file);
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

void addTrainOptions(CLI::App& cmd, TrainOptions& o);
// Runs (or resumes) into dir. progress: print a progress line per iteration. With
// several ranks (comm) the run is data-parallel and rank 0 alone writes and prints.
// stop: asked before each iteration; true ends the run there (its files saved).
TrainSummary runTraining(const TrainOptions& o, const std::string& dir, bool resume, bool progress, const std::string& assets,
                         Communicator& comm = singleProcess(), const std::function<bool()>& stop = {});

void addTrainCommand(CLI::App& app, const std::string& assets, Communicator& comm);

}  // namespace sparring::lab
