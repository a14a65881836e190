#pragma once
// A task-agnostic low-level controller (the LLC paper, Publication V,
// section B2): pi_H(a | s, g_1..g_H), the action that
// moves an env from state s toward the next H target states. States and targets are
// normalized by the exploration data's mean and sd; a high-level controller acting
// through it (LlcEnv) gives targets as mean + a sd with a in [-1, 1].
//
// Built here: supervised pre-training on the exploration data (each tuple's action from
// its state and the H states its episode went on to, an L1 loss on the mean action,
// Adam 1e-3, batches of 256, the paper's 20k steps by default) and the target-tracking
// error that measures an LLC. The RL stage after it: controllers/llc/llc_reinforcement.h.
#include <Eigen/Core>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "controllers/learning/gaussian_policy.h"
#include "controllers/llc/exploration.h"

namespace sparring {

class LocomotionEnv;

struct Llc {
  std::string env, method;  // the env it controls, the exploration it learned from
  int horizon = 1, actionRepeat = 1;
  std::vector<std::string> observationNames;
  Eigen::VectorXd stateMean, stateSd;  // of the exploration data's states
  GaussianPolicy policy;               // input: (1 + H) normalized states; output: the action, in the env's bounds

  int observations() const { return static_cast<int>(stateMean.size()); }
  // The network's input for state s and targets (observations x H).
  void input(const Eigen::Ref<const Eigen::VectorXd>& s, const Eigen::Ref<const Eigen::MatrixXd>& targets,
             Eigen::Ref<Eigen::VectorXd> x) const;
  // The mean action.
  void act(const Eigen::Ref<const Eigen::VectorXd>& s, const Eigen::Ref<const Eigen::MatrixXd>& targets,
           Eigen::Ref<Eigen::VectorXd> action) const;
};

// "llc.json": format sparring-llc v1 (the policy inside, as a policy object).
void saveLlc(const Llc& llc, const std::string& path);
Llc loadLlc(const std::string& path);  // AssetError naming the file and field

// The tuples whose episode goes on for H - 1 more steps: the pre-training samples.
std::vector<long> llcSamples(const ExplorationData& data, int horizon);
// The H states after tuple k (observations x H): its next state, its continuations'.
Eigen::MatrixXd continuation(const ExplorationData& data, long k, int horizon);

struct LlcPretraining {
  int horizon = 1;
  long steps = 20000;  // Adam steps
  int batch = 256;
  double learningRate = 1e-3;
  std::vector<int> hidden{64, 64};
  uint64_t seed = 1;
};

// A fresh LLC for the data (normalization from it, the action std a third of the half range).
Llc makeLlc(const ExplorationData& data, int horizon, const std::vector<int>& hidden, uint64_t seed);

// Supervised pre-training, resumable: `done` Adam steps of `adam` are already in llc.
// progress(step, loss) every 500 steps and at the end; loss: the mean L1 action error
// of the last 500 steps' batches.
class Adam;
void pretrainLlc(Llc& llc, Adam& adam, long& done, const ExplorationData& data, const LlcPretraining& options,
                 const std::function<void(long, double)>& progress = {});

// Target tracking, the LLC's measure: from `pairs` data states (seeded), the LLC acts
// H steps toward the data's continuation (targets shifted each step, the last
// repeated); the error is the mean over steps of mean_i(w_i |o_i - g_i|), w = 1 for the
// root's entries and 0.2 for the joints' (B2's reward, negated). The same pairs can be
// replayed with the data's own actions (what the data reaches from the restored state)
// or with the rest pose held, as baselines.
enum class TrackingPolicy { Llc, RecordedActions, HoldRest };
double trackingError(const Llc& llc, LocomotionEnv& env, const ExplorationData& data, int pairs, uint64_t seed,
                     TrackingPolicy policy = TrackingPolicy::Llc);
Eigen::VectorXd trackingWeights(const std::vector<std::string>& observationNames);

}  // namespace sparring
