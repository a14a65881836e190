#pragma once
// Several copies of an environment stepped together, on worker threads. Episodes
// reset automatically; the observation that ended an episode is kept (truncated
// episodes bootstrap from it). Env i's e-th episode is seeded from (seed, first + i, e)
// (first: the index of env 0 among all ranks' envs in data-parallel training), and
// each env is stepped by exactly one task per step, so results do not depend on the
// thread count.
#include <functional>
#include <memory>
#include <vector>

#include "controllers/learning/env.h"
#include "controllers/rollout_pool.h"

namespace sparring {

struct EpisodeRecord {
  double reward = 0;  // undiscounted return
  int length = 0;
  // How it ended: a fall (terminated), a low step reward (terminated too), or the time limit.
  bool fell = false, lowReward = false, timeLimit = false;
};

class VectorEnv {
 public:
  using Factory = std::function<std::unique_ptr<Env>()>;
  VectorEnv(const Factory& make, int count, int threads, int first = 0);

  void reset(uint64_t seed);
  // actions: actions x count. Fills rewards, ends and the next observations.
  void step(const Eigen::MatrixXd& actions);

  int count() const { return static_cast<int>(envs_.size()); }
  const EnvSpec& spec() const { return envs_[0]->spec(); }
  const Eigen::MatrixXd& observations() const { return obs_; }       // after reset/step
  const Eigen::MatrixXd& finalObservations() const { return final_; } // of envs whose episode ended
  const std::vector<StepResult>& results() const { return results_; }
  // Episodes finished since the last call.
  std::vector<EpisodeRecord> takeFinishedEpisodes();
  void setTrainingIteration(long iteration) {
    for (auto& e : envs_) e->setTrainingIteration(iteration);
  }
  // Seconds spent stepping environments (the physics), for throughput reports.
  double stepSeconds() const { return stepSeconds_; }

 private:
  std::vector<std::unique_ptr<Env>> envs_;
  std::unique_ptr<RolloutPool> pool_;
  uint64_t seed_ = 0;
  int first_ = 0;
  std::vector<uint64_t> episodes_;
  std::vector<EpisodeRecord> running_, finished_;
  Eigen::MatrixXd obs_, final_;
  std::vector<StepResult> results_;
  double stepSeconds_ = 0;
};

}  // namespace sparring
