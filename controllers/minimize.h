#pragma once
// Offline minimisation: runs an optimizer to termination, optionally with IPOP
// restarts (Auger & Hansen 2005: after each stop without reaching the target, restart
// from a new point with the population doubled).
#include <functional>

#include "controllers/optimizer.h"

namespace sparring {

struct MinimizeOptions {
  OptimizerKind kind = OptimizerKind::CmaEs;
  OptimizerOptions options;        // termination, seed, bounds, initial population
  Eigen::VectorXd x0;
  double sigma0 = 0.5;
  int restarts = 0;                // IPOP restarts after the first run
  // Restart points: uniform in [restartLow, restartHigh]^n (default: x0 again).
  double restartLow = 0, restartHigh = 0;
};

struct MinimizeResult {
  Eigen::VectorXd best;
  double bestFitness = 0;
  long evaluations = 0, generations = 0;
  int runs = 0;
  int finalPopulation = 0;
  StopReason lastStop = StopReason::None;
  double optimizerSeconds = 0;     // time inside ask/tell (objective excluded)
};

using Objective = std::function<double(const Eigen::Ref<const Eigen::VectorXd>&)>;

MinimizeResult minimize(const Objective& f, const MinimizeOptions& settings);

}  // namespace sparring
