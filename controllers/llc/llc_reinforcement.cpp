#include "controllers/llc/llc_reinforcement.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include "controllers/learning/locomotion_env.h"
#include "controllers/learning/losses.h"
#include "controllers/learning/vector_env.h"
#include "controllers/rollout_pool.h"

namespace sparring {

LlcReinforcer::LlcReinforcer(Llc& llc, std::vector<const Llc*> children, const ExplorationData& data, const MakeLocomotionEnv& make,
                             const LlcReinforcement& o)
    : llc_(llc), children_(std::move(children)), data_(data), o_(o) {
  llc_.policy.setPrecision(Precision::Single);  // the batch passes in float: several times faster
  if (static_cast<int>(children_.size()) != llc.horizon - 1)
    throw std::invalid_argument("an LLC of horizon " + std::to_string(llc.horizon) + " needs its " + std::to_string(llc.horizon - 1) +
                                " children (horizons " + std::to_string(llc.horizon - 1) + " .. 1), not " + std::to_string(children_.size()));
  for (size_t j = 0; j < children_.size(); ++j) {
    const Llc& c = *children_[j];
    const int want = llc.horizon - 1 - static_cast<int>(j);
    if (c.horizon != want || c.env != llc.env || c.observationNames != llc.observationNames || c.actionRepeat != llc.actionRepeat)
      throw std::invalid_argument("child " + std::to_string(j + 1) + " is not an LLC of horizon " + std::to_string(want) + " for this '" + llc.env + "'");
  }
  if (o.repeats < 1 || o.samples < o.repeats || o.samples % o.repeats != 0)
    throw std::invalid_argument("the samples per iteration (" + std::to_string(o.samples) + ") must be a positive multiple of the repeats (" +
                                std::to_string(o.repeats) + ")");
  if (o.batch < 1 || o.updates < 0) throw std::invalid_argument("the minibatch size must be positive and the updates not negative");
  pairs_ = llcSamples(data, llc.horizon);
  if (pairs_.empty()) throw std::invalid_argument("the data has no episode of " + std::to_string(llc.horizon) + " steps");
  weights_ = trackingWeights(llc.observationNames);
  const int threads = std::max(1, o.threads);
  for (int t = 0; t < threads; ++t) envs_.push_back(make());
  pool_ = std::make_unique<RolloutPool>(threads);
  AdamOptions ao;
  ao.learningRate = o.learningRate;
  meanAdam_ = Adam(llc.policy.meanParameters().size(), ao);
  stdAdam_ = Adam(llc.policy.stdParameters().size(), ao);
}

LlcReinforcer::~LlcReinforcer() = default;

double LlcReinforcer::attempt(LocomotionEnv& env, const Llc& llc, const std::vector<const Llc*>& children,
                              const Eigen::Ref<const Eigen::VectorXd>& start, const Eigen::MatrixXd& g,
                              const Eigen::Ref<const Eigen::VectorXd>& first, const Eigen::VectorXd& w) {
  Eigen::VectorXd o(start.size()), a(first.size());
  env.resetToPose(env.poseFromObservation(start), o);
  env.step(first, o);
  double q = -(w.array() * (o - g.col(0)).array().abs()).mean();
  for (int h = 1; h < llc.horizon; ++h) {
    const Llc& child = *children[static_cast<size_t>(h - 1)];  // horizon H - h: the targets still ahead
    child.act(o, g.rightCols(llc.horizon - h), a);
    env.step(a, o);
    q -= (w.array() * (o - g.col(h)).array().abs()).mean();
  }
  return q;
}

LlcIteration LlcReinforcer::iterate(long iteration) {
  const int n = llc_.observations(), H = llc_.horizon, M = o_.samples, actions = llc_.policy.actions();
  const int inputs = n * (1 + H);
  std::mt19937_64 rng(mixSeed(o_.seed, 0x4C1, static_cast<uint64_t>(iteration)));
  std::uniform_int_distribution<size_t> pick(0, pairs_.size() - 1);
  std::uniform_real_distribution<double> uniform(0, 1);
  std::normal_distribution<double> normal(0, 1);

  // The pairs and their targets.
  std::vector<long> start(static_cast<size_t>(M));
  std::vector<Eigen::MatrixXd> targets(static_cast<size_t>(M));
  Eigen::MatrixXd x(inputs, M);
  for (int p = 0; p < M; p += o_.repeats) {
    const long k = pairs_[pick(rng)];
    Eigen::MatrixXd g = continuation(data_, k, H);
    const double r = uniform(rng);
    if (r >= o_.continuationShare && r < o_.continuationShare + o_.blendShare) {
      const Eigen::MatrixXd other = continuation(data_, pairs_[pick(rng)], H);
      for (int h = 0; h < H; ++h) g.col(h) += (h + 1.0) / H * (other.col(h) - g.col(h));
    } else if (r >= o_.continuationShare + o_.blendShare) {
      g.colwise() = data_.observations.col(pairs_[pick(rng)]);
    }
    for (int j = 0; j < o_.repeats; ++j) {
      start[static_cast<size_t>(p + j)] = k;
      targets[static_cast<size_t>(p + j)] = g;
      llc_.input(data_.observations.col(k), g, x.col(p + j));
    }
  }
  // The first actions: the collecting policy's, sampled from its normal truncated at 2 sd.
  Eigen::MatrixXd oldMean, oldLogStd;
  llc_.policy.forward(x, oldMean, oldLogStd);
  Eigen::MatrixXd a(actions, M);
  for (int p = 0; p < M; ++p)
    for (int i = 0; i < actions; ++i) {
      double z = normal(rng);
      while (std::abs(z) > 2) z = normal(rng);
      a(i, p) = oldMean(i, p) + std::exp(oldLogStd(i, p)) * z;
    }
  Eigen::RowVectorXd q(M);
  pool_->run(M, [&](int p, int worker) {
    q[p] = attempt(*envs_[static_cast<size_t>(worker)], llc_, children_, data_.observations.col(start[static_cast<size_t>(p)]),
                   targets[static_cast<size_t>(p)], a.col(p), weights_);
  });
  LlcIteration out;
  out.meanQ = q.mean();
  out.simulatedSteps = static_cast<long>(M) * H;

  // Advantages: the repeats' mean as baseline, clipped below, scaled, positive only.
  Eigen::RowVectorXd adv(M);
  for (int p = 0; p < M; p += o_.repeats) adv.segment(p, o_.repeats) = q.segment(p, o_.repeats).array() - q.segment(p, o_.repeats).mean();
  const double mean = adv.mean(), sd = std::sqrt((adv.array() - mean).square().mean());
  Eigen::RowVectorXd weight = Eigen::RowVectorXd::Zero(M);
  if (sd > 1e-12) weight = (adv.array().max(mean - o_.negativeClip * sd) / sd).max(0.0).matrix();

  // The update: weighted NLL + KL(new || old) over minibatches.
  Eigen::MatrixXd bx(inputs, o_.batch), ba(actions, o_.batch), bOldMean(actions, o_.batch), bOldLogStd(actions, o_.batch);
  Eigen::RowVectorXd bw(o_.batch), dLogp;
  Eigen::MatrixXd mu, logStd, dMean, dLogStd;
  Eigen::VectorXd gMean, gStd;
  std::uniform_int_distribution<int> sample(0, M - 1);
  for (int u = 0; u < o_.updates; ++u) {
    for (int b = 0; b < o_.batch; ++b) {
      const int p = sample(rng);
      bx.col(b) = x.col(p), ba.col(b) = a.col(p), bw[b] = weight[p];
      bOldMean.col(b) = oldMean.col(p), bOldLogStd.col(b) = oldLogStd.col(p);
    }
    llc_.policy.forward(bx, mu, logStd);
    const Eigen::RowVectorXd logp = GaussianLogProb::value(ba, mu, logStd);
    double loss = weightedLikelihoodLoss(logp, bw, dLogp);
    GaussianLogProb::gradients(ba, mu, logStd, dMean, dLogStd);
    dMean = dMean.array().rowwise() * dLogp.array();
    dLogStd = dLogStd.array().rowwise() * dLogp.array();
    // KL(new || old) per dim: (s_old - s) + (var + (mu - mu_old)^2) / (2 var_old) - 1/2.
    const Eigen::ArrayXXd oldVar = (2 * bOldLogStd.array()).exp(), var = (2 * logStd.array()).exp(), diff = mu.array() - bOldMean.array();
    const double scale = o_.klWeight / o_.batch;
    loss += scale * ((bOldLogStd.array() - logStd.array()) + (var + diff.square()) / (2 * oldVar) - 0.5).sum();
    dMean += (scale * diff / oldVar).matrix();
    dLogStd += (scale * (var / oldVar - 1)).matrix();
    gMean.setZero(llc_.policy.meanParameters().size());
    gStd.setZero(llc_.policy.stdParameters().size());
    llc_.policy.backwardMean(dMean, gMean);
    llc_.policy.backwardStd(dLogStd, gStd);
    clipGradientNorm({&gMean, &gStd}, o_.maxGradNorm);
    meanAdam_.step(llc_.policy.meanParameters(), gMean);
    stdAdam_.step(llc_.policy.stdParameters(), gStd);
    out.loss = loss;
  }
  Eigen::MatrixXd one(inputs, 1), m1, s1;
  one.col(0) = x.col(0);
  llc_.policy.forward(one, m1, s1);
  out.meanStd = s1.array().exp().mean();
  return out;
}

}  // namespace sparring
