#pragma once
// On-policy policy-gradient training: PPO and PPO-CMA in one codebase, so that each
// PPO-CMA feature can be switched on and off (the seed paper's controlled comparison).
//
// One iteration: collect iterationSteps transitions from a VectorEnv with the current
// stochastic policy; estimate advantages with GAE; update.
//   PPO: clipped surrogate, value loss, per-minibatch advantage normalization,
//        several epochs of minibatches, Adam, joint gradient-norm clip, learning-rate
//        annealing (CleanRL's continuous-action PPO).
//   PPO-CMA: train the critic first, then GAE with it; advantages divided by their
//        standard deviation (not centred); negative advantages dropped (ppo-cma) or
//        mirrored around the old mean (ppo-cma-m); the variance network is trained on
//        the last H iterations' positive-advantage samples with the mean held fixed,
//        then the mean network on this iteration's (and the mirrored ones); an
//        advantage-weighted likelihood, no clipping. Details follow the paper's code
//        (ppocma/ppocma): the mirror kernel is the mean over action dimensions of
//        exp(-0.5 ((a - mean) / std)^2), and the initial std is half the action range.
//
// Data-parallel PPO (a Communicator of K ranks, as OpenAI Baselines' MPI Adam): the
// config's envs are the job's, each rank steps envs / K of them; the observation and
// reward scales learn from every rank's steps (gathered each step, so they match one
// process exactly); the action noise and the minibatches are drawn as one process
// draws them, each rank computing its share of a minibatch's gradient; the shares
// are summed, and every rank takes the same Adam step. The result equals a one-process
// run with the same envs and seed up to the rounding of the split gradient sums.
#include <deque>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "controllers/learning/adam.h"
#include "controllers/learning/communicator.h"
#include "controllers/learning/gaussian_policy.h"
#include "controllers/learning/running_norm.h"
#include "controllers/learning/shrinking_scaler.h"
#include "controllers/learning/vector_env.h"
#include "controllers/rollout_pool.h"

namespace sparring {

enum class Algorithm { Ppo, PpoCma, PpoCmaMirror };
enum class CriticLoss { Squared, Absolute };
// Running: Gymnasium's running mean and sd, updated every step (CleanRL's PPO).
// Shrinking: PPO-CMA's code's scaler, updated once per iteration; the variance
// history keeps raw states and scales them when it trains. Running is the default
// for both algorithms: PPO-CMA-m with the shrinking scaler led at 300k steps but
// scored lower at 1M on hopper and halfcheetah, and level on walker2d and pendulum.
enum class ObservationScaling { Running, Shrinking };
const char* algorithmName(Algorithm a);
bool parseAlgorithm(const std::string& name, Algorithm& out);

struct TrainerOptions {
  Algorithm algorithm = Algorithm::Ppo;
  uint64_t seed = 1;
  long totalSteps = 1000000;      // for learning-rate annealing
  int envs = 1, threads = 1;
  int iterationSteps = 2048;      // N: transitions per iteration (all envs together)
  double gamma = 0.99, lambda = 0.95;
  double learningRate = 3e-4;
  bool annealLearningRate = true;
  // > 0: the learning rate and PPO's clip fall by max(1 - iteration / K, 1e-3), as
  // Publication II's code (K 5000); 0: the learning rate falls to 0 at totalSteps.
  long annealIterations = 0;
  double maxGradNorm = 0.5;       // <= 0: none
  bool normalizeObservations = true, normalizeRewards = true;
  ObservationScaling observationScaling = ObservationScaling::Running;
  PolicyOptions policy;
  bool learnStd = true;           // false: the policy's std stays at its initial value
  std::vector<int> valueHidden{64, 64};
  // The update's arithmetic (the networks' parameters and rollouts stay double):
  // single precision is several times faster and learns the same.
  Precision precision = Precision::Single;
  // The critic's loss and the lambda of its targets (TD(lambda) returns; 1 = Monte Carlo,
  // bootstrapped only where an episode is cut by a time limit or by the batch's end).
  // Both algorithms default to CleanRL's squared error on the GAE lambda's returns.
  // PPO-CMA's code uses absolute error on Monte-Carlo returns (Absolute, 1). It also
  // feeds the critic the time step, because it treats time limits as terminal;
  // bootstrapping there, as here, is the other remedy.
  CriticLoss criticLoss = CriticLoss::Squared;
  double returnLambda = -1;       // < 0: the GAE lambda
  // PPO
  int epochs = 10, minibatch = 64;
  double clip = 0.2, valueCoef = 0.5, entropyCoef = 0;
  // PPO-CMA
  int history = 9;                // H
  int updateSteps = 100;          // Adam steps for the critic, the variance and the mean
  int cmaMinibatch = 512;

  // The published defaults of each algorithm (CleanRL's PPO; PPO-CMA's paper and code).
  static TrainerOptions defaults(Algorithm a);
  // Publication II's PPO as released (baselines ppo1, section A4): 64x64 tanh, a squashed
  // mean, N 4096, lr 1e-4, 25 epochs of 256, value weight 1, no normalization, std 1.
  static TrainerOptions selfImitation();
};

struct IterationReport {
  long iteration = 0, steps = 0;
  int episodes = 0;               // finished during the iteration
  double meanReturn = 0;          // of those episodes (NaN if none)
  double meanLength = 0;
  // The shares of those episodes that a fall, a low step reward and the time limit ended.
  double fellShare = 0, lowRewardShare = 0, timeLimitShare = 0;
  double policyStd = 0;           // mean over the batch and the action dimensions
  double valueLoss = 0;
  double learningRate = 0;
  double seconds = 0, envSeconds = 0;  // wall time of the iteration and of env stepping in it
};

class Trainer {
 public:
  // comm: the ranks this trainer is one of (PPO only when there are several).
  Trainer(const TrainerOptions& config, const VectorEnv::Factory& make, Communicator& comm = singleProcess());

  IterationReport iterate();
  long steps() const { return steps_; }
  long iteration() const { return iteration_; }
  const TrainerOptions& config() const { return config_; }

  GaussianPolicy& policy() { return policy_; }
  Mlp& value() { return value_; }
  RunningNormalizer& observationNormalizer() { return obsNorm_; }
  ShrinkingScaler& observationScaler() { return scaler_; }  // with ObservationScaling::Shrinking
  RunningNormalizer& returnNormalizer() { return returnNorm_; }
  Adam& meanAdam() { return meanAdam_; }
  Adam& stdAdam() { return stdAdam_; }
  Adam& valueAdam() { return valueAdam_; }
  // Continue from a checkpoint's counters (its networks are loaded separately).
  void resumeAt(long iteration, long steps) { iteration_ = iteration, steps_ = steps; }
  // Rank 0's networks, Adam moments, scales and counters to every rank (after a
  // checkpoint is loaded, and after each iteration so rounding never drifts apart).
  void shareFromRoot();
  Communicator& communicator() { return comm_; }

 private:
  struct Batch {
    Eigen::MatrixXd obs, nextObs, actions, mean, logStd;  // columns: t * envs + env
    Eigen::MatrixXd rawObs, rawNextObs;                   // before scaling (shrinking scaler only)
    Eigen::VectorXd logProb, values, rewards;
    std::vector<char> ends, terminated;
    std::vector<double> advantages, returns;
  };
  struct WeightedSamples {
    Eigen::MatrixXd obs, actions;
    Eigen::VectorXd weights;
  };

  // A share of a PPO minibatch (at most kUpdateChunk of its columns): networks of its
  // own, so that chunks compute side by side, and its gradients.
  static constexpr int kUpdateChunk = 128;
  struct UpdateChunk {
    GaussianPolicy policy;
    Mlp value;
    Eigen::VectorXd gMean, gStd, gValue;
    double valueLoss = 0;
  };
  void minibatchGradient(UpdateChunk& chunk, const std::vector<int>& columns, const std::vector<double>& advantages, double minibatch);
  RolloutPool& updatePool();

  void collect();
  void estimateAdvantages();
  double updatePpo();
  double updatePpoCma();
  double trainCritic(int steps, int minibatch);
  double criticLoss(const Eigen::RowVectorXd& v, const Eigen::RowVectorXd& target, Eigen::RowVectorXd& dV) const;
  // This iteration's positive-advantage samples (and their batch columns) and, with
  // mirroring, the mirrored negatives.
  void weightedSamples(WeightedSamples& positive, std::vector<int>& positiveColumns, WeightedSamples& mirrored) const;
  bool shrinkingScaler() const {
    return config_.normalizeObservations && config_.observationScaling == ObservationScaling::Shrinking;
  }
  std::vector<int> minibatchIndices(int population, int size);
  void normalized(const Eigen::MatrixXd& raw, Eigen::MatrixXd& out) const;

  void gatherSteps(const Eigen::MatrixXd& local, Eigen::MatrixXd& all);
  void gatherAdvantages();
  bool ownsEnv(int env) const { return env >= firstEnv_ && env < firstEnv_ + envs_.count(); }

  TrainerOptions config_;
  Communicator& comm_;
  int firstEnv_ = 0;       // the index of this rank's first env among the job's
  VectorEnv envs_;
  GaussianPolicy policy_;
  Mlp value_;
  RunningNormalizer obsNorm_, returnNorm_;
  ShrinkingScaler scaler_;
  Adam meanAdam_, stdAdam_, valueAdam_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0, 1};
  Batch batch_;
  std::vector<double> discountedReturn_;  // per env of the job, for reward normalization
  Eigen::MatrixXd jobObservations_;       // every rank's current observations (env order)
  std::vector<double> jobAdvantages_;     // every rank's advantages, in one process's column order
  std::deque<WeightedSamples> history_;
  std::vector<UpdateChunk> chunks_;
  std::unique_ptr<RolloutPool> updatePool_;  // the update's threads (config threads)
  long steps_ = 0, iteration_ = 0;
  double clip_ = 0;  // this iteration's PPO clip (annealed with the learning rate as released)
  bool envsReady_ = false;
};

// Deterministic (mean-action) episodes of a policy: their mean return and length.
struct Evaluation {
  double meanReturn = 0, meanLength = 0;
  int episodes = 0, falls = 0;  // falls: episodes that terminated before the time limit
  double rewardPerStep() const { return meanLength > 0 ? meanReturn / meanLength : 0; }  // the imitation papers' measure
};
Evaluation evaluateEpisodes(const GaussianPolicy& policy, const RunningNormalizer* normalizer, Env& env, int episodes, uint64_t seed);
inline double evaluatePolicy(const GaussianPolicy& policy, const RunningNormalizer* normalizer, Env& env, int episodes, uint64_t seed) {
  return evaluateEpisodes(policy, normalizer, env, episodes, seed).meanReturn;
}

}  // namespace sparring
