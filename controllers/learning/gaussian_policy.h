#pragma once
// A diagonal Gaussian policy: a mean network and either a free log-std vector (PPO)
// or a separate network for the log-variance (PPO-CMA, and "state-dependent std").
// With softClip the outputs are squashed as in PPO-CMA's code: the mean into the
// action bounds, the log-variance into [log(0.01^2), log(range^2)].
#include <Eigen/Core>
#include <random>
#include <vector>

#include "controllers/learning/mlp.h"

namespace sparring {

enum class StdMode { Free, Network };

struct PolicyOptions {
  std::vector<int> hidden{64, 64};
  Activation activation = Activation::Tanh;
  StdMode std = StdMode::Free;
  bool softClip = false;
  double initStd = 0.5;  // initial standard deviation, in half action ranges
};

// Log-density of a diagonal Gaussian per column, and its derivatives.
struct GaussianLogProb {
  static Eigen::RowVectorXd value(const Eigen::MatrixXd& a, const Eigen::MatrixXd& mean, const Eigen::MatrixXd& logStd);
  // d logp / d mean and d logp / d logStd, elementwise.
  static void gradients(const Eigen::MatrixXd& a, const Eigen::MatrixXd& mean, const Eigen::MatrixXd& logStd,
                        Eigen::MatrixXd& dMean, Eigen::MatrixXd& dLogStd);
  static double entropy(const Eigen::VectorXd& logStd);  // of one state
};

class GaussianPolicy {
 public:
  GaussianPolicy() = default;
  GaussianPolicy(int observations, Eigen::VectorXd low, Eigen::VectorXd high, const PolicyOptions& config, std::mt19937_64& rng);

  int observations() const { return mean_.inputs(); }
  int actions() const { return mean_.outputs(); }
  const PolicyOptions& config() const { return config_; }
  const Eigen::VectorXd& low() const { return low_; }
  const Eigen::VectorXd& high() const { return high_; }

  // Batch (observations x B) -> mean and logStd (actions x B); keeps the caches.
  void forward(const Eigen::MatrixXd& obs, Eigen::MatrixXd& mean, Eigen::MatrixXd& logStd);
  // Adds the parameter gradients of a loss with the given output gradients (last forward).
  void backwardMean(const Eigen::MatrixXd& dMean, Eigen::VectorXd& grad);
  void backwardStd(const Eigen::MatrixXd& dLogStd, Eigen::VectorXd& grad);
  // One state, no allocation (inside rollouts).
  void infer(const Eigen::Ref<const Eigen::VectorXd>& obs, Eigen::Ref<Eigen::VectorXd> mean, Eigen::Ref<Eigen::VectorXd> logStd) const;

  // Two parameter groups, trained separately by PPO-CMA.
  Eigen::VectorXd& meanParameters() { return mean_.parameters(); }
  Eigen::VectorXd& stdParameters() { return config_.std == StdMode::Free ? freeLogStd_ : std_.parameters(); }
  const Eigen::VectorXd& meanParameters() const { return mean_.parameters(); }
  const Eigen::VectorXd& stdParameters() const { return config_.std == StdMode::Free ? freeLogStd_ : std_.parameters(); }
  const Mlp& meanNet() const { return mean_; }
  const Mlp& stdNet() const { return std_; }
  Mlp& meanNet() { return mean_; }
  Mlp& stdNet() { return std_; }
  const Eigen::VectorXd& freeLogStd() const { return freeLogStd_; }

  // The arithmetic of forward() and the backward passes, for both networks.
  void setPrecision(Precision p) { mean_.setPrecision(p), std_.setPrecision(p); }

  // Used by loading: replace the networks (shapes are checked by the caller).
  void assign(Mlp mean, Mlp std, Eigen::VectorXd freeLogStd);

 private:
  double minLogVar() const;
  const Eigen::VectorXd& maxLogVar() const { return maxLogVar_; }

  PolicyOptions config_;
  Eigen::VectorXd low_, high_, maxLogVar_;
  Mlp mean_, std_;
  Eigen::VectorXd freeLogStd_;
  Eigen::MatrixXd meanRaw_, stdRaw_;  // network outputs before squashing (last forward)
  int batch_ = 0;
};

}  // namespace sparring
