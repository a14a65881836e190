#pragma once
// What a landscape is a landscape of: a cost (lower is better) of a parameter vector,
// from the thesis' Publication IV. Two kinds over any lab env:
//   trajectory optimization: the parameters are a whole open-loop action sequence
//     (horizon x actions) from a fixed start (the env's reset with fixed seeds);
//   policy optimization: the parameters are a policy's weights (a linear policy, or a
//     trained network from a policy file), the cost its mean negated return over K
//     episodes with fixed seeds.
// Every cost is a pure function of the parameters, so grids evaluate in any order on
// any number of workers and give the same bits.
#include <Eigen/Core>
#include <functional>
#include <memory>
#include <string>

#include "controllers/learning/env.h"

namespace sparring {

class Objective {
 public:
  virtual ~Objective() = default;
  virtual double cost(const Eigen::VectorXd& parameters) = 0;  // one instance per worker thread
};

struct LandscapeProblem {
  std::string kind;                   // "trajectory", "linear-policy", "policy", "pendulum-gain", "boxer-reach"
  std::string env;                    // the env it runs (a policy file's own when the settings name none)
  int horizon = 0;                    // steps per episode (0: not an env's episodes)
  int dimension = 0;
  Eigen::VectorXd center;             // the point the slices and the Hessian are taken around
  double scale = 1;                   // a unit slice coordinate moves this far (Euclidean) in parameter space
  std::function<std::unique_ptr<Objective>()> makeObjective;  // a fresh copy (own env) per worker
};

struct EpisodeOptions {
  std::string env;
  std::string assets;
  EnvOptions options;
  int horizon = 0;                // steps per episode (0: the env's time limit)
  int episodes = 1;               // K: the cost is the mean over episodes with seeds mixSeed(seed, k)
  uint64_t seed = 1;
  bool earlyTermination = true;   // off: a fall does not end the episode, the actions play on
};

// Open-loop actions, in the env's action units; center: all zeros (the ready pose of
// a target-angle env, no torque for torques). Actions outside the bounds are clipped
// by the env, as always.
LandscapeProblem trajectoryProblem(const EpisodeOptions& s);
// a = W obs + b, clipped; center: zeros (a policy that always acts 0).
LandscapeProblem linearPolicyProblem(const EpisodeOptions& s);
// A trained policy's mean network (deterministic actions), center: its weights; the
// env and its options come from the file unless settings name them.
LandscapeProblem policyFileProblem(const EpisodeOptions& s, const std::string& policyFile);
// The thesis' pendulum case: torque = theta * angle, one parameter.
LandscapeProblem pendulumGainProblem(const EpisodeOptions& s);

}  // namespace sparring
