#pragma once
// The LLC paper's RL stage (its section B2), after
// pre-training: the LLC of horizon H learns its first action from simulated H-step
// attempts at reaching target states.
//
// One iteration: draw `samples / repeats` (start state, H targets) pairs from the
// exploration data (80 % its continuation, 10 % that blended toward another's by
// (h+1)/H, 10 % one other data state held for all H steps); run each `repeats` times
// from the restored start: the first action sampled from the LLC (a normal truncated at
// 2 sd), steps 2..H by the child LLCs H-1 .. 1 on their mean actions. Q sums the steps'
// rewards -mean_i(w_i |o_i - g_i|) (the code's L1, w = 1 for the root's entries, 0.2 for
// the joints'). The baseline is the mean Q of a pair's repeats (no value network); the
// advantages are clipped below at mean - 1 sd, divided by their sd, and only the
// positive ones are used. Then `updates` Adam minibatches on the advantage-weighted
// negative log-likelihood plus klWeight x KL(new || the collecting policy), the joint
// gradient norm clipped at 0.5. Every draw comes from (seed, iteration), so a resumed
// run is the same run, and the result is the same at any thread count.
#include <memory>
#include <vector>

#include "controllers/learning/adam.h"
#include "controllers/llc/exploration.h"
#include "controllers/llc/llc.h"

namespace sparring {

class RolloutPool;

struct LlcReinforcement {
  int samples = 15000;  // one-attempt simulations per iteration (a multiple of repeats)
  int repeats = 4;      // attempts per (start, targets) pair: their mean Q is the baseline
  int updates = 1000, batch = 256;
  double learningRate = 1e-3, klWeight = 10, maxGradNorm = 0.5;
  double negativeClip = 1;  // advantages below mean - this many sd are raised to it
  double continuationShare = 0.8, blendShare = 0.1;  // the rest: a constant random target
  uint64_t seed = 1;
  int threads = 1;
};

struct LlcIteration {
  double meanQ = 0;     // of the attempts, under the policy that collected them (higher is better)
  double loss = 0;      // the last minibatch's
  double meanStd = 0;   // the policy's action sd after the update
  long simulatedSteps = 0;
};

class LlcReinforcer {
 public:
  // children: the trained LLCs of horizon H-1, H-2, .., 1 (empty for H = 1), the same
  // env's. Throws std::invalid_argument when they do not fit.
  LlcReinforcer(Llc& llc, std::vector<const Llc*> children, const ExplorationData& data, const MakeLocomotionEnv& make,
                const LlcReinforcement& options);
  ~LlcReinforcer();
  LlcIteration iterate(long iteration);

  // The optimizer state, for checkpoints.
  Adam& meanAdam() { return meanAdam_; }
  Adam& stdAdam() { return stdAdam_; }

  // One attempt: from start state s toward targets g (observations x H), the first
  // action given, the children doing the rest; returns Q.
  static double attempt(LocomotionEnv& env, const Llc& llc, const std::vector<const Llc*>& children,
                        const Eigen::Ref<const Eigen::VectorXd>& start, const Eigen::MatrixXd& targets,
                        const Eigen::Ref<const Eigen::VectorXd>& firstAction, const Eigen::VectorXd& weights);

 private:
  Llc& llc_;
  std::vector<const Llc*> children_;
  const ExplorationData& data_;
  LlcReinforcement o_;
  std::vector<long> pairs_;  // data tuples whose episode goes on for H steps
  Eigen::VectorXd weights_;
  std::vector<std::unique_ptr<LocomotionEnv>> envs_;  // one per worker
  std::unique_ptr<RolloutPool> pool_;
  Adam meanAdam_, stdAdam_;
};

}  // namespace sparring
