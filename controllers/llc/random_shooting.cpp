#include "controllers/llc/random_shooting.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <stdexcept>

#include "controllers/rollout_pool.h"

namespace sparring {

namespace {

// One executed step's plan: rollouts x horizon actions, the parents that forks made,
// and the index of the best rollout's actions at every planned step.
struct Plan {
  std::vector<Eigen::MatrixXd> actions;  // per planned step: actions x rollouts
  std::vector<std::vector<int>> parent;  // per planned step: the rollout it continues (-1 at the start)
  Eigen::VectorXd returns;
  int length = 0;                        // planned steps simulated (all falling ends it early)

  std::vector<Eigen::VectorXd> best() const {
    Eigen::Index k = 0;
    returns.maxCoeff(&k);
    std::vector<Eigen::VectorXd> out(static_cast<size_t>(length));
    int n = static_cast<int>(k);
    for (int t = length - 1; t >= 0; --t) {
      out[static_cast<size_t>(t)] = actions[static_cast<size_t>(t)].col(n);
      n = parent[static_cast<size_t>(t)][static_cast<size_t>(n)];
    }
    return out;
  }
};

}  // namespace

ShootingResult runRandomShooting(const std::function<std::unique_ptr<Env>()>& make, const RandomShooting& o,
                                 const std::function<void(int, double, double)>& progress) {
  const auto start = std::chrono::steady_clock::now();
  if (o.rollouts < 2) throw std::invalid_argument("random shooting needs at least 2 rollouts");
  const int threads = std::max(1, o.episode.threads);
  std::vector<std::unique_ptr<Env>> workers;
  for (int t = 0; t < threads; ++t) workers.push_back(make());
  std::unique_ptr<Env> actor = make();
  const EnvSpec& spec = actor->spec();
  EnvSnapshot now;
  if (!actor->snapshot(now)) throw std::invalid_argument("env '" + spec.name + "' cannot branch rollouts from a snapshot (the ODE locomotion envs can)");
  const int N = o.rollouts;
  const int horizon = o.horizon > 0 ? o.horizon : std::max(1, static_cast<int>(5.0 / spec.stepSeconds));
  const int steps = o.episode.steps > 0 ? o.episode.steps : spec.maxSteps;
  const int planned = static_cast<int>(o.planShare * N);  // rollouts n <= planned follow the plan
  const Eigen::VectorXd mid = 0.5 * (spec.low + spec.high), range = spec.high - spec.low;

  std::mt19937_64 rng(o.episode.seed);
  std::normal_distribution<double> normal(0, 1);
  std::uniform_real_distribution<double> uniform(0, 1);
  RolloutPool pool(threads);
  std::vector<EnvSnapshot> branch(static_cast<size_t>(N));
  std::vector<double> reward(static_cast<size_t>(N));
  std::vector<char> fell(static_cast<size_t>(N));
  std::vector<Eigen::VectorXd> observation;
  for (int w = 0; w < threads; ++w) observation.emplace_back(spec.observations);
  std::vector<Eigen::VectorXd> lastPlan;
  Eigen::VectorXd obs(spec.observations);
  actor->reset(o.episode.startSeed, obs);

  ShootingResult out;
  Plan plan;
  for (int step = 0; step < steps; ++step) {
    actor->snapshot(now);
    plan.actions.assign(static_cast<size_t>(horizon), Eigen::MatrixXd(spec.actions, N));
    plan.parent.assign(static_cast<size_t>(horizon), std::vector<int>(static_cast<size_t>(N)));
    std::fill(plan.parent[0].begin(), plan.parent[0].end(), -1);  // later steps' parents are set by the forks
    plan.returns.setZero(N);
    plan.length = horizon;
    for (int t = 0; t < horizon; ++t) {
      Eigen::MatrixXd& a = plan.actions[static_cast<size_t>(t)];
      for (int n = 0; n < N; ++n) {
        const bool followPlan = t + 1 < static_cast<int>(lastPlan.size()) && n <= planned;
        const double noise = followPlan ? n / (N - 1.0) / o.planShare : 0;
        const bool useNormal = followPlan || uniform(rng) < 0.5;
        for (int i = 0; i < spec.actions; ++i) {
          double v = followPlan ? lastPlan[static_cast<size_t>(t + 1)][i] + noise * range[i] * normal(rng)
                     : useNormal ? mid[i] + range[i] * normal(rng)
                                 : spec.low[i] + range[i] * uniform(rng);
          a(i, n) = std::clamp(v, spec.low[i], spec.high[i]);
        }
      }
      pool.run(N, [&](int n, int w) {
        Env& env = *workers[static_cast<size_t>(w)];
        env.restore(t == 0 ? now : branch[static_cast<size_t>(n)]);
        const StepResult r = env.step(a.col(n), observation[static_cast<size_t>(w)]);
        reward[static_cast<size_t>(n)] = r.reward;
        fell[static_cast<size_t>(n)] = r.terminated;  // the time limit is the episode's, not a rollout's
        env.snapshot(branch[static_cast<size_t>(n)]);
      });
      out.simulatedSteps += N;
      for (int n = 0; n < N; ++n) plan.returns[n] += reward[static_cast<size_t>(n)];
      if (t + 1 == horizon) break;
      int bestAlive = -1;
      for (int n = 0; n < N; ++n)
        if (!fell[static_cast<size_t>(n)] && (bestAlive < 0 || plan.returns[n] > plan.returns[bestAlive])) bestAlive = n;
      if (bestAlive < 0) {  // every rollout fell: plan up to here
        plan.length = t + 1;
        break;
      }
      std::vector<int>& next = plan.parent[static_cast<size_t>(t + 1)];
      for (int n = 0; n < N; ++n) {
        next[static_cast<size_t>(n)] = n;
        if (!fell[static_cast<size_t>(n)]) continue;
        next[static_cast<size_t>(n)] = bestAlive;
        plan.returns[n] = plan.returns[bestAlive];
        branch[static_cast<size_t>(n)] = branch[static_cast<size_t>(bestAlive)];
      }
    }
    lastPlan = plan.best();
    const StepResult r = actor->step(lastPlan[0], obs);
    out.actions.push_back(lastPlan[0]);
    out.rewards.push_back(r.reward);
    out.bestPlanned.push_back(plan.returns.maxCoeff());
    out.meanPlanned.push_back(plan.returns.mean());
    out.totalReturn += r.reward;
    out.episodeSteps = step + 1;
    if (progress) progress(step + 1, r.reward, plan.returns.maxCoeff());
    if (r.terminated) break;  // a fall ends the episode
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace sparring
