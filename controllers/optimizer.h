#pragma once
// One ask/tell interface for every evolution strategy (CMA-ES, sep-CMA-ES, LM-MA-ES, predictive
// sampling), so callers swap optimizers by configuration. Minimisation.
//
// A generation: ask() gives the population (columns; feasible when bounded), the
// caller may inject() its own candidates in place of some columns, evaluates all of
// them and calls tell() with their fitness. No heap allocation per generation; the
// RNG is owned and seeded; the best-so-far is always available (anytime use).
#include <Eigen/Core>
#include <boost/random/normal_distribution.hpp>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>
#include <memory>
#include <random>
#include <string>

namespace sparring {

enum class OptimizerKind { CmaEs, LmMaEs, Sampling, SepCmaEs };
OptimizerKind parseOptimizerKind(const std::string& name);  // "cmaes", "lmmaes", "sampling", "sepcmaes"
const char* optimizerName(OptimizerKind kind);

enum class StopReason { None, Target, MaxIterations, MaxEvaluations, TolFun, TolX, Condition };
const char* stopReasonName(StopReason r);

struct OptimizerOptions {
  int populationSize = 0;           // 0: 4 + floor(3 ln n)
  uint64_t seed = 1;
  bool activeCovariance = false;    // CMA-ES: negative weights (active CMA)
  Eigen::VectorXd lower, upper;     // box bounds; empty: unbounded
  // Termination (checked in tell()).
  double targetFitness = -std::numeric_limits<double>::infinity();
  long maxIterations = std::numeric_limits<long>::max();
  long maxEvaluations = std::numeric_limits<long>::max();
  double tolFun = 1e-12;            // range of best fitness over recent generations and of the current population
  double tolX = 1e-12;              // all coordinate step sizes below this
  double maxCondition = 1e14;       // CMA-ES: condition number of C
  // CMA-ES: the eigendecomposition of C runs every multiplier * lambda / ((c1 + cmu) n 10)
  // evaluations; 1 is the tutorial's (and pycma's) schedule. At n = 48 that is every
  // generation and the O(n^3) eigensolve is 85 % of the optimizer's time; 20 decomposes
  // every ~7 generations for at most ~4 % more evaluations on the test functions
  // (`sparring-bench optimize --eigen-gap 1` vs the default; figures in the #3 note).
  double eigenGapMultiplier = 20.0;
  // Predictive sampling: keep sigma fixed (the nominal moves, the noise does not).
};

class Optimizer {
 public:
  Optimizer(int dimension, const OptimizerOptions& options);
  virtual ~Optimizer() = default;

  int dimension() const { return n_; }
  int populationSize() const { return lambda_; }

  // Restart the search from mean with step size sigma (scalar or per coordinate);
  // keeps the best-so-far unless clearBest.
  void reset(const Eigen::VectorXd& mean, double sigma, bool clearBest = false);
  void reset(const Eigen::VectorXd& mean, const Eigen::VectorXd& sigmas, bool clearBest = false);

  // Move the search to a new mean but keep what it has learned (CMA-ES: covariance,
  // step size, paths); forgets the best-so-far. Optimizers without such state reset
  // with their current sigma. For rolling-horizon use.
  void recenter(const Eigen::VectorXd& mean);

  const Eigen::MatrixXd& ask();                       // n x lambda
  void inject(int column, const Eigen::VectorXd& x);  // replace a candidate of the current ask()
  void tell(const Eigen::VectorXd& fitness);          // one value per column

  const Eigen::VectorXd& best() const { return best_; }
  double bestFitness() const { return bestFitness_; }
  virtual const Eigen::VectorXd& mean() const = 0;
  virtual double sigma() const = 0;
  long generation() const { return generation_; }
  long evaluations() const { return evaluations_; }
  StopReason stopReason() const { return stop_; }
  bool stopped() const { return stop_ != StopReason::None; }
  bool bounded() const { return lower_.size() == n_; }
  const Eigen::VectorXd& lower() const { return lower_; }
  const Eigen::VectorXd& upper() const { return upper_; }

 protected:
  virtual void doReset(const Eigen::VectorXd& mean, const Eigen::VectorXd& sigmas) = 0;
  virtual void doRecenter(const Eigen::VectorXd& mean) { doReset(mean, Eigen::VectorXd::Constant(n_, sigma())); }
  virtual void sample(Eigen::MatrixXd& population) = 0;  // fill all columns
  // ranking[i]: column of the i-th best. injected[k]: column k did not come from sample().
  virtual void update(const Eigen::VectorXd& fitness, const Eigen::VectorXi& ranking) = 0;
  virtual StopReason checkStop() const { return StopReason::None; }
  const std::vector<bool>& injected() const { return injected_; }
  double standardNormal() { return normal_(rng_); }
  // Column k's step as an update reads it, (x_k - mean) / sigma, into y. An injected or
  // repaired candidate's step is clipped to Mahalanobis norm sqrt(n) + 2n/(n+2) (Hansen's
  // rule), as mahalanobisNorm(y) measures it for the optimizer's own distribution.
  template <class MahalanobisNorm>
  void candidateStep(int k, const Eigen::VectorXd& mean, double sigma, Eigen::Ref<Eigen::VectorXd> y,
                     MahalanobisNorm mahalanobisNorm) const {
    y = (population_.col(k) - mean) / sigma;
    if (!injected_[k]) return;
    const double limit = std::sqrt(static_cast<double>(n_)) + 2.0 * n_ / (n_ + 2);
    const double norm = mahalanobisNorm(y);
    if (norm > limit) y *= limit / norm;
  }

  int n_, lambda_;
  OptimizerOptions options_;
  Eigen::MatrixXd population_;

 private:
  void clipToBounds(Eigen::Ref<Eigen::VectorXd> x) const;

  Eigen::VectorXd lower_, upper_, best_;
  double bestFitness_ = std::numeric_limits<double>::infinity();
  std::vector<bool> injected_;
  Eigen::VectorXi ranking_;
  Eigen::VectorXd recentBest_;  // ring buffer for tolFun
  long generation_ = 0, evaluations_ = 0;
  bool asked_ = false;
  StopReason stop_ = StopReason::None;
  std::mt19937_64 rng_;
  boost::random::normal_distribution<double> normal_{0.0, 1.0};  // ziggurat: ~2x std's polar method
};

int defaultPopulationSize(int n);

std::unique_ptr<Optimizer> makeOptimizer(OptimizerKind kind, int dimension, const OptimizerOptions& options);

}  // namespace sparring
