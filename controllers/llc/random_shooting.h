#pragma once
// The LLC paper's online high-level controller (its section B3): random
// shooting, model-predictive. At every executed step N rollouts of a fixed horizon
// branch from the current state. Rollout n <= N/2 follows the last best plan shifted
// by one step, plus normal noise of sd 2n/(N-1) times the action range (rollout 0 is
// the shifted plan itself); the others draw every action normally (the bounds' middle,
// sd the range) or uniformly within the bounds, half and half. A rollout that falls
// continues as a copy of the best surviving one (its return and state), so the budget
// goes to the living. The best rollout's first action is executed and the rest of it,
// shifted, seeds the next step. Samples are clipped to the bounds, so the plan is what
// was simulated. Deterministic at any thread count: every draw is made serially.
#include <Eigen/Core>
#include <functional>
#include <memory>
#include <vector>

#include "controllers/learning/env.h"
#include "controllers/llc/hlc_episode.h"

namespace sparring {

struct RandomShooting {
  HlcEpisode episode;     // its steps are the executed ones; its seed the sampler's
  int rollouts = 250;     // N
  int horizon = 0;        // planned steps (0: 5 s of env steps, as the released code)
  double planShare = 0.5; // of the rollouts seeded by the last plan
};

struct ShootingResult {
  double totalReturn = 0;  // of the executed steps
  int episodeSteps = 0;    // executed (a fall ends the episode early)
  std::vector<Eigen::VectorXd> actions;                 // executed, per step
  std::vector<double> rewards, bestPlanned, meanPlanned;  // per executed step
  long simulatedSteps = 0;  // env steps of all rollouts
  double seconds = 0;
};

// make: a fresh env (one per worker and one to act); it must support snapshots.
// Throws std::invalid_argument if it does not.
ShootingResult runRandomShooting(const std::function<std::unique_ptr<Env>()>& make, const RandomShooting& options,
                                 const std::function<void(int step, double reward, double bestPlanned)>& progress = {});

}  // namespace sparring
