#include "controllers/llc/trajectory_optimization.h"

#include <chrono>
#include <limits>

#include "controllers/rollout_pool.h"
#include "controllers/sep_cmaes.h"

namespace sparring {

Eigen::VectorXd stepAction(const Eigen::Ref<const Eigen::VectorXd>& x, int step, int steps, int llcHorizon, int block) {
  if (llcHorizon == 0) return x.segment(static_cast<long>(step) * block, block);
  Eigen::VectorXd a(static_cast<long>(llcHorizon) * block);
  for (int h = 0; h < llcHorizon; ++h) a.segment(h * block, block) = x.segment(static_cast<long>(std::min(step + h, steps - 1)) * block, block);
  return a;
}

TrajectoryResult optimizeTrajectory(const std::function<std::unique_ptr<Env>()>& make, int llcHorizon, int targetSize,
                                    const TrajectoryOptimization& o,
                                    const std::function<void(int, double, double)>& progress) {
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::unique_ptr<Env>> envs;
  const int threads = std::max(1, o.episode.threads);
  for (int t = 0; t < threads; ++t) envs.push_back(make());
  const EnvSpec& spec = envs[0]->spec();
  const int steps = o.episode.steps > 0 ? o.episode.steps : spec.maxSteps;
  const int block = llcHorizon > 0 ? targetSize : spec.actions;
  const int n = steps * block;
  OptimizerOptions oo;
  oo.populationSize = o.population;
  oo.seed = o.episode.seed;
  oo.tolFun = 0, oo.tolX = 0;  // the budget ends the run, as the released code's
  SepCmaEs es(n, oo);
  es.reset(Eigen::VectorXd::Zero(n), o.sigma0, true);
  RolloutPool pool(threads);
  auto episode = [&](Env& env, const Eigen::Ref<const Eigen::VectorXd>& x, std::vector<Eigen::VectorXd>* actions, int* length) {
    Eigen::VectorXd obs(spec.observations);
    env.reset(o.episode.startSeed, obs);
    double total = 0;
    for (int t = 0; t < steps; ++t) {
      const Eigen::VectorXd a = stepAction(x, t, steps, llcHorizon, block);
      if (actions) actions->push_back(a);
      const StepResult r = env.step(a, obs);
      total += r.reward;
      if (length) *length = t + 1;
      if (r.terminated) break;  // a fall ends the episode; the time limit is the trajectory's
    }
    return total;
  };
  TrajectoryResult out;
  Eigen::VectorXd returns(o.population);
  for (int it = 0; it < o.iterations && !es.stopped(); ++it) {
    const Eigen::MatrixXd& pop = es.ask();
    pool.run(static_cast<int>(pop.cols()), [&](int k, int worker) { returns[k] = episode(*envs[worker], pop.col(k), nullptr, nullptr); });
    es.tell(-returns);
    out.evaluations += pop.cols();
    out.bestPerIteration.push_back(-es.bestFitness());
    out.meanPerIteration.push_back(returns.mean());
    if (progress) progress(it + 1, -es.bestFitness(), returns.mean());
  }
  out.bestReturn = episode(*envs[0], es.best(), &out.actions, &out.episodeSteps);  // replayed: the same bits
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace sparring
