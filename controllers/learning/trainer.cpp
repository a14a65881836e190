#include "controllers/learning/trainer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "controllers/learning/gae.h"
#include "controllers/learning/losses.h"

namespace sparring {

namespace {
using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

Eigen::MatrixXd columns(const Eigen::MatrixXd& m, const std::vector<int>& idx) {
  Eigen::MatrixXd out(m.rows(), idx.size());
  for (size_t k = 0; k < idx.size(); ++k) out.col(k) = m.col(idx[k]);
  return out;
}
template <class It>
auto concatenate(It first, It last) -> typename std::iterator_traits<It>::value_type {
  typename std::iterator_traits<It>::value_type out;
  long total = 0;
  for (It i = first; i != last; ++i) total += i->weights.size();
  out.obs.resize(first->obs.rows(), total);
  out.actions.resize(first->actions.rows(), total);
  out.weights.resize(total);
  long at = 0;
  for (It i = first; i != last; ++i) {
    const long k = i->weights.size();
    out.obs.middleCols(at, k) = i->obs;
    out.actions.middleCols(at, k) = i->actions;
    out.weights.segment(at, k) = i->weights;
    at += k;
  }
  return out;
}

Eigen::VectorXd entries(const Eigen::VectorXd& v, const std::vector<int>& idx) {
  Eigen::VectorXd out(idx.size());
  for (size_t k = 0; k < idx.size(); ++k) out[k] = v[idx[k]];
  return out;
}
}  // namespace

const char* algorithmName(Algorithm a) {
  switch (a) {
    case Algorithm::Ppo: return "ppo";
    case Algorithm::PpoCma: return "ppo-cma";
    case Algorithm::PpoCmaMirror: return "ppo-cma-m";
  }
  return "?";
}

bool parseAlgorithm(const std::string& name, Algorithm& out) {
  for (Algorithm a : {Algorithm::Ppo, Algorithm::PpoCma, Algorithm::PpoCmaMirror})
    if (name == algorithmName(a)) return out = a, true;
  return false;
}

TrainerOptions TrainerOptions::defaults(Algorithm a) {
  TrainerOptions c;
  c.algorithm = a;
  if (a == Algorithm::Ppo) return c;  // CleanRL's ppo_continuous_action
  // PPO-CMA (paper and code): 2 x 128 leaky ReLU, separate squashed mean and
  // log-variance networks, N = 4000, Adam 5e-4, minibatch 512, no gradient clipping.
  c.iterationSteps = 4000;
  c.learningRate = 5e-4;
  c.annealLearningRate = false;
  c.maxGradNorm = 0;
  c.normalizeRewards = false;
  c.policy.hidden = {128, 128};
  c.policy.activation = Activation::LeakyRelu;
  c.policy.std = StdMode::Network;
  c.policy.softClip = true;
  c.policy.initStd = 1.0;  // the code's initial Gaussian covers the action range
  c.valueHidden = {128, 128};
  // The code's critic (absolute error on Monte-Carlo returns) is available through
  // criticLoss and returnLambda but is not the default: here it learned less (pendulum,
  // 200k steps, 3 seeds: -240 against -206; hopper, seed 1: 601 against 1065).
  return c;
}

TrainerOptions TrainerOptions::selfImitation() {
  // It differs from the released code in three ways: its lr and clip fall by
  // max(1 - iteration / 5000, 1e-3) where here that takes annealIterations = 5000 (the
  // default anneals the lr over the run); it collects whole episodes until it has over
  // 4096 steps where here an iteration is 4096 steps; and it gives every episode end the
  // value 0 where here a time limit bootstraps.
  TrainerOptions c;
  c.iterationSteps = 4096;
  c.learningRate = 1e-4;
  c.clip = 0.2;
  c.valueCoef = 1;
  c.entropyCoef = 0;
  c.epochs = 25;
  c.minibatch = 256;
  c.gamma = 0.99, c.lambda = 0.95;
  c.maxGradNorm = 0;
  c.normalizeObservations = c.normalizeRewards = false;
  c.policy.hidden = c.valueHidden = {64, 64};
  c.policy.activation = Activation::Tanh;
  c.policy.softClip = true;  // a squashed mean, as its tanh
  c.policy.initStd = 1.0;    // log-std 0 over the [-1, 1] action range
  return c;
}

namespace {
// This rank's share of the job's envs; the checks a data-parallel job needs first.
int rankEnvs(const TrainerOptions& c, const Communicator& comm) {
  const int ranks = comm.size();
  if (ranks == 1) return c.envs;
  if (c.algorithm != Algorithm::Ppo)
    throw std::invalid_argument(std::string("data-parallel training runs PPO only, not ") + algorithmName(c.algorithm) + " (run it as one process)");
  if (c.normalizeObservations && c.observationScaling == ObservationScaling::Shrinking)
    throw std::invalid_argument("data-parallel training needs the running observation scaling, not the shrinking one");
  if (c.envs % ranks != 0)
    throw std::invalid_argument("--envs " + std::to_string(c.envs) + " cannot be split over " + std::to_string(ranks) +
                                " ranks: give a multiple of the rank count (each rank steps envs / ranks)");
  return c.envs / ranks;
}
}  // namespace

Trainer::Trainer(const TrainerOptions& config, const VectorEnv::Factory& make, Communicator& comm)
    : config_(config),
      comm_(comm),
      firstEnv_(comm.rank() * rankEnvs(config, comm)),
      envs_(make, rankEnvs(config, comm), config.threads, firstEnv_),
      rng_(config.seed) {
  if (config.iterationSteps < config.envs) throw std::invalid_argument("iteration steps must be at least the env count");
  if (!(config.returnLambda <= 1)) throw std::invalid_argument("the critic's return lambda must be at most 1 (< 0: the GAE lambda)");
  if (config.minibatch < 1 || config.cmaMinibatch < 1 || config.epochs < 1 || config.history < 1)
    throw std::invalid_argument("minibatch, epochs and history must be positive");
  const EnvSpec& spec = envs_.spec();
  std::mt19937_64 init(mixSeed(config.seed, 0x1417));
  policy_ = GaussianPolicy(spec.observations, spec.low, spec.high, config.policy, init);
  std::vector<int> widths{spec.observations};
  widths.insert(widths.end(), config.valueHidden.begin(), config.valueHidden.end());
  widths.push_back(1);
  value_ = Mlp(widths, config.policy.activation);
  value_.initOrthogonal(init, config.policy.activation == Activation::Tanh ? 1.0 : std::sqrt(2.0), 1.0);
  obsNorm_ = RunningNormalizer(spec.observations);
  scaler_ = ShrinkingScaler(spec.observations);
  if (shrinkingScaler()) obsNorm_ = scaler_.normalizer();
  returnNorm_ = RunningNormalizer(1);
  AdamOptions o;
  o.learningRate = config.learningRate;
  meanAdam_ = Adam(policy_.meanParameters().size(), o);
  stdAdam_ = Adam(policy_.stdParameters().size(), o);
  valueAdam_ = Adam(value_.parameterCount(), o);
}

double Trainer::criticLoss(const Eigen::RowVectorXd& v, const Eigen::RowVectorXd& target, Eigen::RowVectorXd& dV) const {
  return config_.criticLoss == CriticLoss::Absolute ? absoluteErrorLoss(v, target, dV) : squaredErrorLoss(v, target, dV);
}

void Trainer::normalized(const Eigen::MatrixXd& raw, Eigen::MatrixXd& out) const {
  if (config_.normalizeObservations) obsNorm_.normalize(raw, out);
  else out = raw;
}

std::vector<int> Trainer::minibatchIndices(int population, int size) {
  std::vector<int> idx(population);
  std::iota(idx.begin(), idx.end(), 0);
  std::shuffle(idx.begin(), idx.end(), rng_);
  idx.resize(std::min(population, size));
  return idx;
}

void Trainer::collect() {
  envs_.setTrainingIteration(iteration_);
  const int envs = envs_.count(), jobEnvs = config_.envs;
  const int perEnv = (config_.iterationSteps + jobEnvs - 1) / jobEnvs;
  const int n = perEnv * envs;  // this rank's columns
  const EnvSpec& spec = envs_.spec();
  Batch& b = batch_;
  b.obs.resize(spec.observations, n);
  b.nextObs.resize(spec.observations, n);
  const bool shrinking = shrinkingScaler();  // raw states are kept only for its rescaling
  if (shrinking) {
    b.rawObs.resize(spec.observations, n);
    b.rawNextObs.resize(spec.observations, n);
  }
  b.actions.resize(spec.actions, n);
  b.mean.resize(spec.actions, n);
  b.logStd.resize(spec.actions, n);
  b.logProb.resize(n);
  b.rewards.resize(n);
  b.ends.assign(n, 0);
  b.terminated.assign(n, 0);
  if (!envsReady_) {
    // Fresh episodes at the start of a run (or of a resumed one), seeded by the iteration.
    envs_.reset(mixSeed(config_.seed, 0xE5, iteration_));
    discountedReturn_.assign(jobEnvs, 0.0);
    gatherSteps(envs_.observations(), jobObservations_);
    envsReady_ = true;
  }
  Eigen::MatrixXd x, mean, logStd, next, mine(spec.observations + 2, envs), all;
  for (int t = 0; t < perEnv; ++t) {
    const Eigen::MatrixXd& raw = envs_.observations();
    if (config_.normalizeObservations && !shrinking) obsNorm_.update(jobObservations_);
    normalized(raw, x);
    policy_.forward(x, mean, logStd);
    Eigen::MatrixXd action(spec.actions, envs);
    // The noise of every env of the job, in one process's order: this rank uses its own.
    for (int i = 0; i < jobEnvs; ++i)
      for (int d = 0; d < spec.actions; ++d) {
        const double z = normal_(rng_);
        if (ownsEnv(i)) action(d, i - firstEnv_) = mean(d, i - firstEnv_) + std::exp(logStd(d, i - firstEnv_)) * z;
      }
    // PPO keeps the sampled action (the env clips it); PPO-CMA learns from the action
    // executed, clipped to the bounds, as its code does: otherwise samples beyond a
    // bound that acted like the bound itself would keep the variance wide.
    if (config_.algorithm != Algorithm::Ppo)
      for (int i = 0; i < envs; ++i) action.col(i) = action.col(i).cwiseMax(spec.low).cwiseMin(spec.high);
    const Eigen::RowVectorXd logp = GaussianLogProb::value(action, mean, logStd);
    const int first = t * envs;
    b.obs.middleCols(first, envs) = x;
    if (shrinking) b.rawObs.middleCols(first, envs) = raw;
    b.actions.middleCols(first, envs) = action;
    b.mean.middleCols(first, envs) = mean;
    b.logStd.middleCols(first, envs) = logStd;
    b.logProb.segment(first, envs) = logp.transpose();
    envs_.step(action);
    // Every rank's rewards, ends and next observations: the scales learn from the job's.
    const int o = spec.observations;
    mine.topRows(o) = envs_.observations();
    for (int i = 0; i < envs; ++i) mine(o, i) = envs_.results()[i].reward, mine(o + 1, i) = envs_.results()[i].done();
    gatherSteps(mine, all);
    jobObservations_ = all.topRows(o);
    // The state after the step: the final observation where an episode ended.
    Eigen::MatrixXd after = envs_.observations();
    for (int i = 0; i < jobEnvs; ++i) {
      double reward = all(o, i);
      const bool done = all(o + 1, i) != 0;
      if (config_.normalizeRewards) {
        discountedReturn_[i] = discountedReturn_[i] * config_.gamma + reward;
        returnNorm_.update(Eigen::MatrixXd::Constant(1, 1, discountedReturn_[i]));
        reward /= std::sqrt(returnNorm_.variance()[0] + 1e-8);
        if (done) discountedReturn_[i] = 0;
      }
      if (!ownsEnv(i)) continue;
      const int k = i - firstEnv_;
      const StepResult& r = envs_.results()[k];
      if (r.done()) after.col(k) = envs_.finalObservations().col(k);
      b.rewards[first + k] = reward;
      b.ends[first + k] = r.done();
      b.terminated[first + k] = r.terminated;
    }
    normalized(after, next);
    b.nextObs.middleCols(first, envs) = next;
    if (shrinking) b.rawNextObs.middleCols(first, envs) = after;
  }
  if (shrinking) {
    // As PPO-CMA's code does: the scaler learns from the iteration's states, and the
    // critic and the policy then train on them scaled by the updated scale.
    scaler_.update(b.rawObs);
    obsNorm_ = scaler_.normalizer();
    normalized(b.rawObs, b.obs);
    normalized(b.rawNextObs, b.nextObs);
  }
  steps_ += static_cast<long>(perEnv) * jobEnvs;
}

void Trainer::gatherSteps(const Eigen::MatrixXd& local, Eigen::MatrixXd& all) {
  // Column-major: rank r's block lands in the columns of its envs.
  all.resize(local.rows(), local.cols() * comm_.size());
  comm_.gather(local.data(), local.size(), all.data());
}

void Trainer::gatherAdvantages() {
  const int n = static_cast<int>(batch_.advantages.size()), envs = envs_.count(), jobEnvs = config_.envs;
  const int perEnv = n / envs;
  std::vector<double> ranks(static_cast<size_t>(n) * comm_.size());
  comm_.gather(batch_.advantages.data(), n, ranks.data());
  jobAdvantages_.resize(ranks.size());
  for (int t = 0; t < perEnv; ++t)
    for (int i = 0; i < jobEnvs; ++i) jobAdvantages_[t * jobEnvs + i] = ranks[(i / envs) * n + t * envs + i % envs];
}

void Trainer::estimateAdvantages() {
  Batch& b = batch_;
  const int n = static_cast<int>(b.obs.cols()), envs = envs_.count(), perEnv = n / envs;
  b.values = value_.forward(b.obs).row(0).transpose();
  const Eigen::VectorXd nextValues = value_.forward(b.nextObs).row(0).transpose();
  const double returnLambda = config_.returnLambda < 0 ? config_.lambda : config_.returnLambda;
  const bool ownReturnLambda = returnLambda != config_.lambda;
  std::vector<double> r(perEnv), v(perEnv), nv(perEnv), adv, ret;
  std::vector<char> ends(perEnv);
  b.advantages.assign(n, 0);
  b.returns.assign(n, 0);
  for (int i = 0; i < envs; ++i) {
    for (int t = 0; t < perEnv; ++t) {
      const int j = t * envs + i;
      r[t] = b.rewards[j];
      v[t] = b.values[j];
      nv[t] = b.terminated[j] ? 0.0 : nextValues[j];
      ends[t] = b.ends[j];
    }
    generalizedAdvantages(r, v, nv, ends, config_.gamma, config_.lambda, adv);
    if (ownReturnLambda) generalizedAdvantages(r, v, nv, ends, config_.gamma, returnLambda, ret);
    for (int t = 0; t < perEnv; ++t) {
      const int j = t * envs + i;
      b.advantages[j] = adv[t];
      b.returns[j] = (ownReturnLambda ? ret[t] : adv[t]) + v[t];
    }
  }
}

double Trainer::trainCritic(int steps, int minibatch) {
  const int n = static_cast<int>(batch_.obs.cols());
  Eigen::VectorXd targets = Eigen::Map<const Eigen::VectorXd>(batch_.returns.data(), n);
  Eigen::VectorXd grad(value_.parameterCount());
  double loss = 0;
  for (int s = 0; s < steps; ++s) {
    const auto idx = minibatchIndices(n, minibatch);
    const Eigen::MatrixXd v = value_.forward(columns(batch_.obs, idx));
    Eigen::RowVectorXd dV;
    loss = criticLoss(v.row(0), entries(targets, idx).transpose(), dV);
    grad.setZero();
    value_.backward(dV, grad);
    clipGradientNorm({&grad}, config_.maxGradNorm);
    valueAdam_.step(value_.parameters(), grad);
  }
  return loss;
}

RolloutPool& Trainer::updatePool() {
  // Minibatches follow each other every millisecond or so: the threads spin between them.
  if (!updatePool_) updatePool_ = std::make_unique<RolloutPool>(std::max(1, config_.threads), std::chrono::microseconds(2000));
  return *updatePool_;
}

void Trainer::minibatchGradient(UpdateChunk& c, const std::vector<int>& idx, const std::vector<double>& adv, double minibatch) {
  const Batch& b = batch_;
  const double share = idx.size() / minibatch;  // of the minibatch's mean
  c.policy.meanParameters() = policy_.meanParameters();
  c.policy.stdParameters() = policy_.stdParameters();
  c.value.parameters() = value_.parameters();
  c.policy.setPrecision(config_.precision);
  c.value.setPrecision(config_.precision);
  c.gMean.setZero(policy_.meanParameters().size());
  c.gStd.setZero(policy_.stdParameters().size());
  c.gValue.setZero(value_.parameterCount());
  const Eigen::MatrixXd x = columns(b.obs, idx), a = columns(b.actions, idx);
  const Eigen::Map<const Eigen::RowVectorXd> advantages(adv.data(), adv.size());
  Eigen::MatrixXd mean, logStd, dMeanLp, dStdLp;
  c.policy.forward(x, mean, logStd);
  const Eigen::RowVectorXd logp = GaussianLogProb::value(a, mean, logStd);
  GaussianLogProb::gradients(a, mean, logStd, dMeanLp, dStdLp);
  Eigen::RowVectorXd oldLogp(idx.size()), dLogp, dV;
  for (size_t k = 0; k < idx.size(); ++k) oldLogp[k] = b.logProb[idx[k]];
  clippedSurrogateLoss(logp, oldLogp, advantages, clip_, dLogp);
  if (share != 1) dLogp *= share;
  c.policy.backwardMean(dMeanLp.array().rowwise() * dLogp.array(), c.gMean);
  Eigen::MatrixXd dStd = dStdLp.array().rowwise() * dLogp.array();
  dStd.array() -= config_.entropyCoef / minibatch;  // - c_e * mean entropy; d entropy / d logStd = 1
  c.policy.backwardStd(dStd, c.gStd);
  const Eigen::MatrixXd v = c.value.forward(x);
  Eigen::RowVectorXd ret(idx.size());
  for (size_t k = 0; k < idx.size(); ++k) ret[k] = b.returns[idx[k]];
  c.valueLoss = criticLoss(v.row(0), ret, dV);
  if (share != 1) dV *= share, c.valueLoss *= share;
  c.value.backward(config_.valueCoef * dV, c.gValue);
}

double Trainer::updatePpo() {
  gatherAdvantages();
  const int n = static_cast<int>(jobAdvantages_.size()), envs = envs_.count(), jobEnvs = config_.envs;
  const long nMean = policy_.meanParameters().size(), nStd = policy_.stdParameters().size(), nValue = value_.parameterCount();
  Eigen::VectorXd gMean(nMean), gStd(nStd), gValue(nValue), shares(nMean + nStd + nValue + 1);
  double valueLoss = 0;
  std::vector<int> idx;
  for (int epoch = 0; epoch < config_.epochs; ++epoch) {
    std::vector<int> order = minibatchIndices(n, n);  // the job's columns, as one process draws them
    for (int start = 0; start < n; start += config_.minibatch) {
      const int end = std::min(n, start + config_.minibatch);
      const double m = static_cast<double>(end - start);
      Eigen::VectorXd all(end - start);
      for (int k = start; k < end; ++k) all[k - start] = jobAdvantages_[order[k]];
      if (end - start > 1) {
        const double mu = all.mean(), sd = std::sqrt((all.array() - mu).square().sum() / (m - 1));
        all = (all.array() - mu) / (sd + 1e-8);
      }
      // This rank's columns of the minibatch; its gradient is their share of the mean.
      idx.clear();
      std::vector<double> mine;
      for (int k = start; k < end; ++k) {
        const int t = order[k] / jobEnvs, i = order[k] % jobEnvs;
        if (!ownsEnv(i)) continue;
        idx.push_back(t * envs + i - firstEnv_);
        mine.push_back(all[k - start]);
      }
      // The rank's columns in chunks of kUpdateChunk, each its share of the minibatch's
      // mean gradient, computed side by side and summed in chunk order: the same bits
      // at any thread count.
      const int count = static_cast<int>(idx.size()), chunks = (count + kUpdateChunk - 1) / kUpdateChunk;
      if (static_cast<int>(chunks_.size()) < chunks) chunks_.resize(chunks, UpdateChunk{policy_, value_, {}, {}, {}, 0});
      updatePool().run(chunks, [&](int c, int) {
        const int from = c * kUpdateChunk, to = std::min(count, from + kUpdateChunk);
        minibatchGradient(chunks_[c], std::vector<int>(idx.begin() + from, idx.begin() + to),
                          std::vector<double>(mine.begin() + from, mine.begin() + to), m);
      });
      gMean.setZero();
      gStd.setZero();
      gValue.setZero();
      valueLoss = 0;
      for (int c = 0; c < chunks; ++c) {
        gMean += chunks_[c].gMean, gStd += chunks_[c].gStd, gValue += chunks_[c].gValue;
        valueLoss += chunks_[c].valueLoss;
      }
      if (comm_.size() > 1) {
        shares << gMean, gStd, gValue, valueLoss;
        comm_.sum(shares.data(), shares.size());
        gMean = shares.head(nMean), gStd = shares.segment(nMean, nStd), gValue = shares.segment(nMean + nStd, nValue);
        valueLoss = shares[shares.size() - 1];
      }
      clipGradientNorm({&gMean, &gStd, &gValue}, config_.maxGradNorm);
      meanAdam_.step(policy_.meanParameters(), gMean);
      if (config_.learnStd) stdAdam_.step(policy_.stdParameters(), gStd);
      valueAdam_.step(value_.parameters(), gValue);
    }
  }
  return valueLoss;
}

void Trainer::weightedSamples(WeightedSamples& positive, std::vector<int>& pos, WeightedSamples& mirrored) const {
  const Batch& b = batch_;
  const int n = static_cast<int>(b.obs.cols());
  const bool mirror = config_.algorithm == Algorithm::PpoCmaMirror;
  std::vector<int> neg;
  pos.clear();
  for (int j = 0; j < n; ++j) {
    if (b.advantages[j] > 0) pos.push_back(j);
    else if (mirror && b.advantages[j] < 0) neg.push_back(j);
  }
  positive.obs = columns(b.obs, pos);
  positive.actions = columns(b.actions, pos);
  positive.weights.resize(pos.size());
  for (size_t k = 0; k < pos.size(); ++k) positive.weights[k] = b.advantages[pos[k]];
  // A negative-advantage action, mirrored around the old mean, is taken as a positive
  // one (assuming the advantage is locally linear), weighted by |A| and a kernel that
  // trusts the mirror less the farther the action was from the mean.
  mirrored.obs = columns(b.obs, neg);
  mirrored.actions.resize(b.actions.rows(), neg.size());
  mirrored.weights.resize(neg.size());
  for (size_t k = 0; k < neg.size(); ++k) {
    const int j = neg[k];
    const Eigen::ArrayXd z = (b.actions.col(j) - b.mean.col(j)).array() * (-b.logStd.col(j).array()).exp();
    mirrored.actions.col(k) = 2 * b.mean.col(j) - b.actions.col(j);
    mirrored.weights[k] = -b.advantages[j] * (-0.5 * z.square()).exp().mean();
  }
}

double Trainer::updatePpoCma() {
  // 1. The critic first, on this iteration's returns; then advantages with it.
  const double valueLoss = trainCritic(config_.updateSteps, config_.cmaMinibatch);
  estimateAdvantages();
  // 2. Advantages divided by their standard deviation, not centred (PPO-CMA without
  // mirroring zeroes the negatives first, as the paper's code does).
  auto& adv = batch_.advantages;
  if (config_.algorithm == Algorithm::PpoCma)
    for (double& a : adv) a = std::max(a, 0.0);
  double mu = 0, sq = 0;
  for (double a : adv) mu += a;
  mu /= std::max<size_t>(1, adv.size());
  for (double a : adv) sq += (a - mu) * (a - mu);
  const double sd = std::sqrt(sq / std::max<size_t>(1, adv.size()));
  for (double& a : adv) a /= sd + 1e-10;
  WeightedSamples positive, mirrored;
  std::vector<int> positiveColumns;
  weightedSamples(positive, positiveColumns, mirrored);
  history_.push_back(positive);
  // With the shrinking scaler the history keeps raw states, scaled when it trains.
  if (shrinkingScaler()) history_.back().obs = columns(batch_.rawObs, positiveColumns);
  while (static_cast<int>(history_.size()) > config_.history) history_.pop_front();
  if (positive.weights.size() + mirrored.weights.size() == 0) return valueLoss;
  // 3. The variance on the last H iterations' positive samples, the mean held fixed.
  WeightedSamples all = concatenate(history_.begin(), history_.end());
  WeightedSamples current;
  {
    const WeightedSamples both[2] = {positive, mirrored};
    current = concatenate(std::begin(both), std::end(both));
  }
  Eigen::MatrixXd mean, logStd, dMeanLp, dStdLp;
  Eigen::VectorXd grad;
  auto step = [&](const WeightedSamples& s, bool variance) {
    const auto idx = minibatchIndices(static_cast<int>(s.weights.size()), config_.cmaMinibatch);
    Eigen::MatrixXd x = columns(s.obs, idx);
    const Eigen::MatrixXd a = columns(s.actions, idx);
    if (variance && shrinkingScaler()) obsNorm_.normalize(x, x);  // coefficient-wise: in place is safe
    const Eigen::RowVectorXd w = entries(s.weights, idx).transpose();
    policy_.forward(x, mean, logStd);
    GaussianLogProb::gradients(a, mean, logStd, dMeanLp, dStdLp);
    Eigen::RowVectorXd dLogp;
    weightedLikelihoodLoss(GaussianLogProb::value(a, mean, logStd), w, dLogp);
    // Only one of the two networks learns from this step: the other is held fixed.
    if (variance) {
      if (!config_.learnStd) return;
      grad = Eigen::VectorXd::Zero(policy_.stdParameters().size());
      policy_.backwardStd((dStdLp.array().rowwise() * dLogp.array()).matrix(), grad);
      clipGradientNorm({&grad}, config_.maxGradNorm);
      stdAdam_.step(policy_.stdParameters(), grad);
    } else {
      grad = Eigen::VectorXd::Zero(policy_.meanParameters().size());
      policy_.backwardMean((dMeanLp.array().rowwise() * dLogp.array()).matrix(), grad);
      clipGradientNorm({&grad}, config_.maxGradNorm);
      meanAdam_.step(policy_.meanParameters(), grad);
    }
  };
  if (all.weights.size() > 0)
    for (int s = 0; s < config_.updateSteps; ++s) step(all, true);
  // 4. The mean on this iteration's samples, the new variance held fixed.
  if (current.weights.size() > 0)
    for (int s = 0; s < config_.updateSteps; ++s) step(current, false);
  return valueLoss;
}

IterationReport Trainer::iterate() {
  const auto t0 = Clock::now();
  const double envBefore = envs_.stepSeconds();
  rng_.seed(mixSeed(config_.seed, 0x5A, iteration_));
  IterationReport rep;
  double lr = config_.learningRate;
  clip_ = config_.clip;
  if (config_.annealLearningRate && config_.annealIterations > 0) {
    const double factor = std::max(1.0 - double(iteration_) / double(config_.annealIterations), 1e-3);
    lr *= factor, clip_ *= factor;
  } else if (config_.annealLearningRate && config_.totalSteps > 0) {
    lr *= std::max(0.0, 1.0 - double(steps_) / double(config_.totalSteps));
  }
  meanAdam_.setLearningRate(lr);
  stdAdam_.setLearningRate(lr);
  valueAdam_.setLearningRate(lr);
  // Here rather than once: a loaded checkpoint replaces the networks.
  policy_.setPrecision(config_.precision);
  value_.setPrecision(config_.precision);
  collect();
  estimateAdvantages();
  rep.valueLoss = config_.algorithm == Algorithm::Ppo ? updatePpo() : updatePpoCma();
  ++iteration_;
  if (comm_.size() > 1) shareFromRoot();
  // The job's episodes and policy spread: sums over the ranks.
  double totals[8] = {0, 0, 0, batch_.logStd.array().exp().sum(), static_cast<double>(batch_.logStd.size()), 0, 0, 0};
  for (const auto& e : envs_.takeFinishedEpisodes()) {
    totals[0] += 1, totals[1] += e.reward, totals[2] += e.length;
    totals[5] += e.fell, totals[6] += e.lowReward, totals[7] += e.timeLimit;
  }
  comm_.sum(totals, 8);
  rep.iteration = iteration_;
  rep.steps = steps_;
  rep.episodes = static_cast<int>(totals[0]);
  rep.meanReturn = std::numeric_limits<double>::quiet_NaN();
  if (rep.episodes > 0) {
    rep.meanReturn = totals[1] / totals[0];
    rep.meanLength = totals[2] / totals[0];
    rep.fellShare = totals[5] / totals[0], rep.lowRewardShare = totals[6] / totals[0], rep.timeLimitShare = totals[7] / totals[0];
  }
  rep.policyStd = totals[3] / totals[4];
  rep.learningRate = lr;
  rep.seconds = secondsSince(t0);
  rep.envSeconds = envs_.stepSeconds() - envBefore;
  return rep;
}

void Trainer::shareFromRoot() {
  auto share = [&](Eigen::VectorXd& v) { comm_.broadcast(v.data(), v.size()); };
  share(policy_.meanParameters());
  share(policy_.stdParameters());
  share(value_.parameters());
  for (Adam* adam : {&meanAdam_, &stdAdam_, &valueAdam_}) {
    share(adam->firstMoment());
    share(adam->secondMoment());
  }
  for (RunningNormalizer* norm : {&obsNorm_, &returnNorm_}) {
    share(norm->mean());
    share(norm->variance());
    comm_.broadcast(&norm->count(), 1);
  }
  double counters[5] = {double(iteration_), double(steps_), double(meanAdam_.steps()), double(stdAdam_.steps()), double(valueAdam_.steps())};
  comm_.broadcast(counters, 5);
  iteration_ = long(counters[0]), steps_ = long(counters[1]);
  meanAdam_.steps() = long(counters[2]), stdAdam_.steps() = long(counters[3]), valueAdam_.steps() = long(counters[4]);
}

Evaluation evaluateEpisodes(const GaussianPolicy& policy, const RunningNormalizer* normalizer, Env& env, int episodes, uint64_t seed) {
  const EnvSpec& spec = env.spec();
  Eigen::VectorXd obs(spec.observations), x(spec.observations), mean(spec.actions), logStd(spec.actions);
  double total = 0;
  long steps = 0;
  int falls = 0;
  for (int e = 0; e < episodes; ++e) {
    env.reset(mixSeed(seed, 0xE7, e), obs);
    for (;;) {
      if (normalizer) normalizer->normalize(obs, x);
      else x = obs;
      policy.infer(x, mean, logStd);
      const StepResult r = env.step(mean, obs);
      total += r.reward;
      ++steps;
      if (r.terminated) ++falls;
      if (r.done()) break;
    }
  }
  Evaluation out;
  out.episodes = episodes;
  out.falls = falls;
  out.meanReturn = total / std::max(1, episodes);
  out.meanLength = static_cast<double>(steps) / std::max(1, episodes);
  return out;
}

}  // namespace sparring
