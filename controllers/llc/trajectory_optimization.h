#pragma once
// The LLC paper's offline high-level controller (its section B3): separable
// CMA-ES over a whole episode's actions from a fixed start, raw or through an LLC
// (x0 = 0, sigma0 = 1, popsize 32, 200 iterations as the released code). Raw: a step's
// variables are its action. Through an LLC: a step's variables are one target state
// (normalized), and step t's H targets are x[t .. t + H - 1], the last repeated.
// Cost: minus the episode's return (its termination ends a rollout early).
#include <Eigen/Core>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "controllers/learning/env.h"
#include "controllers/llc/hlc_episode.h"

namespace sparring {

struct TrajectoryOptimization {
  HlcEpisode episode;      // its seed is the optimizer's
  int population = 32, iterations = 200;
  double sigma0 = 1;
};

struct TrajectoryResult {
  double bestReturn = 0;
  int episodeSteps = 0;                       // of the best trajectory (termination may end it early)
  std::vector<Eigen::VectorXd> actions;       // the env's actions of the best trajectory, per step
  std::vector<double> bestPerIteration, meanPerIteration;  // returns
  long evaluations = 0;
  double seconds = 0;
};

// make: a fresh env (one per worker). llcHorizon: 0 for raw actions, else the env acts
// through an LLC of that horizon over `targetSize` entries per target.
TrajectoryResult optimizeTrajectory(const std::function<std::unique_ptr<Env>()>& make, int llcHorizon, int targetSize,
                                    const TrajectoryOptimization& options,
                                    const std::function<void(int iteration, double best, double mean)>& progress = {});

// A step's env action from the optimizer's variables x (steps x per-step block, row-major).
Eigen::VectorXd stepAction(const Eigen::Ref<const Eigen::VectorXd>& x, int step, int steps, int llcHorizon, int blockSize);

}  // namespace sparring
