#include "controllers/optimizer.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "controllers/cmaes.h"
#include "controllers/lmmaes.h"
#include "controllers/predictive_sampling.h"
#include "controllers/sep_cmaes.h"

namespace sparring {

OptimizerKind parseOptimizerKind(const std::string& name) {
  if (name == "cmaes") return OptimizerKind::CmaEs;
  if (name == "lmmaes") return OptimizerKind::LmMaEs;
  if (name == "sampling") return OptimizerKind::Sampling;
  if (name == "sepcmaes") return OptimizerKind::SepCmaEs;
  throw std::invalid_argument("unknown optimizer '" + name + "' (expected cmaes, sepcmaes, lmmaes or sampling)");
}

const char* optimizerName(OptimizerKind kind) {
  switch (kind) {
    case OptimizerKind::CmaEs: return "cmaes";
    case OptimizerKind::LmMaEs: return "lmmaes";
    case OptimizerKind::Sampling: return "sampling";
    case OptimizerKind::SepCmaEs: return "sepcmaes";
  }
  return "?";
}

const char* stopReasonName(StopReason r) {
  switch (r) {
    case StopReason::None: return "none";
    case StopReason::Target: return "target";
    case StopReason::MaxIterations: return "maxiter";
    case StopReason::MaxEvaluations: return "maxevals";
    case StopReason::TolFun: return "tolfun";
    case StopReason::TolX: return "tolx";
    case StopReason::Condition: return "condition";
  }
  return "?";
}

int defaultPopulationSize(int n) { return 4 + static_cast<int>(std::floor(3 * std::log(n))); }

Optimizer::Optimizer(int dimension, const OptimizerOptions& options)
    : n_(dimension), options_(options), rng_(options.seed) {
  if (n_ < 1) throw std::invalid_argument("optimizer dimension must be at least 1");
  lambda_ = options.populationSize > 0 ? options.populationSize : defaultPopulationSize(n_);
  if (lambda_ < 2) throw std::invalid_argument("population size must be at least 2");
  if (options.lower.size() || options.upper.size()) {
    if (options.lower.size() != n_ || options.upper.size() != n_)
      throw std::invalid_argument("bounds must have one entry per dimension");
    if ((options.lower.array() > options.upper.array()).any())
      throw std::invalid_argument("lower bound above upper bound");
    lower_ = options.lower;
    upper_ = options.upper;
  }
  population_.resize(n_, lambda_);
  best_ = Eigen::VectorXd::Zero(n_);
  injected_.assign(lambda_, false);
  ranking_.resize(lambda_);
  // tolFun looks at the best fitness of the last 10 + 30 n / lambda generations.
  recentBest_ = Eigen::VectorXd::Constant(10 + static_cast<int>(std::ceil(30.0 * n_ / lambda_)),
                                          std::numeric_limits<double>::infinity());
}

void Optimizer::reset(const Eigen::VectorXd& mean, double sigma, bool clearBest) {
  reset(mean, Eigen::VectorXd::Constant(n_, sigma), clearBest);
}

void Optimizer::reset(const Eigen::VectorXd& mean, const Eigen::VectorXd& sigmas, bool clearBest) {
  if (mean.size() != n_ || sigmas.size() != n_) throw std::invalid_argument("reset: wrong dimension");
  if ((sigmas.array() <= 0).any()) throw std::invalid_argument("reset: sigma must be positive");
  Eigen::VectorXd m = mean;
  if (bounded()) clipToBounds(m);
  doReset(m, sigmas);
  if (clearBest) {
    bestFitness_ = std::numeric_limits<double>::infinity();
    best_ = m;
  }
  recentBest_.setConstant(std::numeric_limits<double>::infinity());
  generation_ = 0;
  evaluations_ = 0;
  stop_ = StopReason::None;
  asked_ = false;
}

void Optimizer::recenter(const Eigen::VectorXd& mean) {
  if (mean.size() != n_) throw std::invalid_argument("recenter: wrong dimension");
  Eigen::VectorXd m = mean;
  if (bounded()) clipToBounds(m);
  doRecenter(m);
  bestFitness_ = std::numeric_limits<double>::infinity();
  best_ = m;
  recentBest_.setConstant(std::numeric_limits<double>::infinity());
  stop_ = StopReason::None;
  asked_ = false;
}

void Optimizer::clipToBounds(Eigen::Ref<Eigen::VectorXd> x) const {
  x = x.cwiseMax(lower_).cwiseMin(upper_);
}

const Eigen::MatrixXd& Optimizer::ask() {
  sample(population_);
  std::fill(injected_.begin(), injected_.end(), false);
  if (bounded()) {
    // Repair: evaluate the nearest feasible point; the update treats a repaired
    // candidate like an injected one (its step is clipped in Mahalanobis norm).
    for (int k = 0; k < lambda_; ++k) {
      auto col = population_.col(k);
      if ((col.array() < lower_.array()).any() || (col.array() > upper_.array()).any()) {
        clipToBounds(col);
        injected_[k] = true;
      }
    }
  }
  asked_ = true;
  return population_;
}

void Optimizer::inject(int column, const Eigen::VectorXd& x) {
  if (!asked_) throw std::logic_error("inject() before ask()");
  if (column < 0 || column >= lambda_ || x.size() != n_) throw std::invalid_argument("inject: bad column or size");
  population_.col(column) = x;
  if (bounded()) clipToBounds(population_.col(column));
  injected_[column] = true;
}

void Optimizer::tell(const Eigen::VectorXd& fitness) {
  if (!asked_) throw std::logic_error("tell() without ask()");
  if (fitness.size() != lambda_) throw std::invalid_argument("tell: one fitness per candidate");
  std::iota(ranking_.begin(), ranking_.end(), 0);
  // NaN ranks last; ties keep column order (stable) for determinism.
  auto key = [&](int i) { return std::isnan(fitness[i]) ? std::numeric_limits<double>::infinity() : fitness[i]; };
  std::stable_sort(ranking_.begin(), ranking_.end(), [&](int a, int b) { return key(a) < key(b); });
  const int top = ranking_[0];
  if (key(top) < bestFitness_) {
    bestFitness_ = key(top);
    best_ = population_.col(top);
  }
  evaluations_ += lambda_;
  recentBest_[generation_ % recentBest_.size()] = key(top);
  update(fitness, ranking_);
  ++generation_;
  asked_ = false;

  if (bestFitness_ <= options_.targetFitness) stop_ = StopReason::Target;
  else if (generation_ >= options_.maxIterations) stop_ = StopReason::MaxIterations;
  else if (evaluations_ >= options_.maxEvaluations) stop_ = StopReason::MaxEvaluations;
  else if (generation_ >= recentBest_.size()) {
    const double spreadHistory = recentBest_.maxCoeff() - recentBest_.minCoeff();
    const double spreadNow = key(ranking_[lambda_ - 1]) - key(top);
    if (std::max(spreadHistory, spreadNow) < options_.tolFun) stop_ = StopReason::TolFun;
  }
  if (stop_ == StopReason::None) stop_ = checkStop();
}

std::unique_ptr<Optimizer> makeOptimizer(OptimizerKind kind, int dimension, const OptimizerOptions& options) {
  switch (kind) {
    case OptimizerKind::CmaEs: return std::make_unique<CmaEs>(dimension, options);
    case OptimizerKind::LmMaEs: return std::make_unique<LmMaEs>(dimension, options);
    case OptimizerKind::Sampling: return std::make_unique<PredictiveSampling>(dimension, options);
    case OptimizerKind::SepCmaEs: return std::make_unique<SepCmaEs>(dimension, options);
  }
  throw std::invalid_argument("unknown optimizer kind");
}

}  // namespace sparring
