#include "controllers/minimize.h"

#include <chrono>
#include <random>

namespace sparring {

MinimizeResult minimize(const Objective& f, const MinimizeOptions& s) {
  using Clock = std::chrono::steady_clock;
  MinimizeResult result;
  result.bestFitness = std::numeric_limits<double>::infinity();
  const int n = static_cast<int>(s.x0.size());
  std::mt19937_64 restartRng(s.options.seed ^ 0x9e3779b97f4a7c15ull);
  OptimizerOptions options = s.options;
  if (options.populationSize <= 0) options.populationSize = defaultPopulationSize(n);
  Eigen::VectorXd start = s.x0, fitness;
  double optimizerTime = 0;

  for (int run = 0; run <= s.restarts; ++run) {
    options.seed = s.options.seed + 1000003ull * run;
    // Budgets are for the whole minimisation, across restarts.
    options.maxEvaluations = s.options.maxEvaluations - result.evaluations;
    if (options.maxEvaluations <= 0) break;
    auto opt = makeOptimizer(s.kind, n, options);
    opt->reset(start, s.sigma0, true);
    fitness.resize(opt->populationSize());
    while (!opt->stopped()) {
      auto t0 = Clock::now();
      const Eigen::MatrixXd& pop = opt->ask();
      optimizerTime += std::chrono::duration<double>(Clock::now() - t0).count();
      for (int k = 0; k < pop.cols(); ++k) fitness[k] = f(pop.col(k));
      t0 = Clock::now();
      opt->tell(fitness);
      optimizerTime += std::chrono::duration<double>(Clock::now() - t0).count();
    }
    result.evaluations += opt->evaluations();
    result.generations += opt->generation();
    result.runs = run + 1;
    result.finalPopulation = opt->populationSize();
    result.lastStop = opt->stopReason();
    if (opt->bestFitness() < result.bestFitness) {
      result.bestFitness = opt->bestFitness();
      result.best = opt->best();
    }
    if (result.bestFitness <= s.options.targetFitness || opt->stopReason() == StopReason::MaxEvaluations) break;
    options.populationSize *= 2;
    if (s.restartHigh > s.restartLow) {
      std::uniform_real_distribution<double> u(s.restartLow, s.restartHigh);
      for (int i = 0; i < n; ++i) start[i] = u(restartRng);
    }
  }
  result.optimizerSeconds = optimizerTime;
  return result;
}

}  // namespace sparring
