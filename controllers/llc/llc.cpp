#include "controllers/llc/llc.h"

#include <algorithm>
#include <cmath>

#include "controllers/learning/adam.h"
#include "controllers/learning/locomotion_env.h"
#include "controllers/learning/policy_json.h"
#include "controllers/learning/vector_env.h"
#include "engine/json_fields.h"

namespace sparring {

void Llc::input(const Eigen::Ref<const Eigen::VectorXd>& s, const Eigen::Ref<const Eigen::MatrixXd>& targets,
                Eigen::Ref<Eigen::VectorXd> x) const {
  const int n = observations();
  x.head(n) = ((s - stateMean).array() / stateSd.array()).matrix();
  for (int h = 0; h < horizon; ++h) x.segment(n * (h + 1), n) = ((targets.col(h) - stateMean).array() / stateSd.array()).matrix();
}

void Llc::act(const Eigen::Ref<const Eigen::VectorXd>& s, const Eigen::Ref<const Eigen::MatrixXd>& targets,
              Eigen::Ref<Eigen::VectorXd> action) const {
  Eigen::VectorXd x(observations() * (1 + horizon)), logStd(action.size());
  input(s, targets, x);
  policy.infer(x, action, logStd);
}

void saveLlc(const Llc& l, const std::string& path) {
  const nlohmann::json j = {{"format", "sparring-llc"},
                            {"version", 1},
                            {"env", l.env},
                            {"method", l.method},
                            {"horizon", l.horizon},
                            {"action_repeat", l.actionRepeat},
                            {"observation_names", l.observationNames},
                            {"state_mean", vectorJson(l.stateMean)},
                            {"state_sd", vectorJson(l.stateSd)},
                            {"policy", policyToJson(l.env, l.policy, nullptr)}};
  writeFileAtomically(path, j.dump() + "\n");
}

Llc loadLlc(const std::string& path) {
  const nlohmann::json doc = JsonField::parseDocument(JsonField::readFile(path), path);
  const JsonField f(doc, path, "");
  f.requireFormat("sparring-llc");
  f.allowOnlyKeys({"format", "version", "env", "method", "horizon", "action_repeat", "observation_names", "state_mean", "state_sd", "policy"});
  Llc l;
  l.env = f["env"].string();
  l.method = f["method"].string();
  l.horizon = f["horizon"].integer();
  if (l.horizon < 1 || l.horizon > 10) f["horizon"].fail("must be between 1 and 10");
  l.actionRepeat = f["action_repeat"].integer();
  if (l.actionRepeat < 1) f["action_repeat"].fail("must be at least 1");
  for (const JsonField& name : f["observation_names"].elements(1)) l.observationNames.push_back(name.string());
  const long n = static_cast<long>(l.observationNames.size());
  l.stateMean = readVector(f["state_mean"], n);
  l.stateSd = readVector(f["state_sd"], n);
  if ((l.stateSd.array() <= 0).any()) f["state_sd"].fail("must be positive");
  PolicyFile p = policyFromJson(f["policy"]);
  if (p.policy.observations() != n * (1 + l.horizon))
    f["policy"].fail("takes " + std::to_string(p.policy.observations()) + " inputs, not the " + std::to_string(n * (1 + l.horizon)) +
                     " of a state and " + std::to_string(l.horizon) + " targets");
  l.policy = std::move(p.policy);
  return l;
}

std::vector<long> llcSamples(const ExplorationData& data, int horizon) {
  std::vector<long> out;
  for (long k = 0; k + horizon - 1 < data.size(); ++k) {
    bool chained = true;
    for (int j = 1; j < horizon && chained; ++j) chained = data.parent[k + j] == k + j - 1;
    if (chained) out.push_back(k);
  }
  return out;
}

Eigen::MatrixXd continuation(const ExplorationData& data, long k, int horizon) {
  Eigen::MatrixXd g(data.next.rows(), horizon);
  for (int h = 0; h < horizon; ++h) g.col(h) = data.next.col(k + h);
  return g;
}

Llc makeLlc(const ExplorationData& data, int horizon, const std::vector<int>& hidden, uint64_t seed) {
  if (horizon < 1 || horizon > data.stepsPerEpisode)
    throw std::invalid_argument("horizon " + std::to_string(horizon) + ": the data's episodes have " + std::to_string(data.stepsPerEpisode) +
                                " steps, so H is 1.." + std::to_string(data.stepsPerEpisode));
  Llc l;
  l.env = data.env, l.method = data.method, l.horizon = horizon, l.actionRepeat = data.actionRepeat;
  l.observationNames = data.observationNames;
  l.stateMean = data.observations.rowwise().mean();
  l.stateSd = ((data.observations.colwise() - l.stateMean).array().square().rowwise().mean().sqrt()).max(1e-6).matrix();
  PolicyOptions c;
  c.hidden = hidden;
  c.softClip = true;     // the mean squashed into the action bounds, as the paper's tanh output
  c.initStd = 1.0 / 3;   // a third of the half action range
  std::mt19937_64 rng(mixSeed(seed, 0x11C));
  const long actions = data.actions.rows();
  l.policy = GaussianPolicy(l.observations() * (1 + horizon), Eigen::VectorXd::Constant(actions, -1), Eigen::VectorXd::Constant(actions, 1), c, rng);
  return l;
}

void pretrainLlc(Llc& l, Adam& adam, long& done, const ExplorationData& data, const LlcPretraining& o,
                 const std::function<void(long, double)>& progress) {
  const std::vector<long> samples = llcSamples(data, l.horizon);
  if (samples.empty()) throw std::invalid_argument("the data has no episode of " + std::to_string(l.horizon) + " steps");
  const int n = l.observations(), inputs = n * (1 + l.horizon), actions = static_cast<int>(data.actions.rows());
  Eigen::MatrixXd x(inputs, o.batch), a(actions, o.batch), mean, logStd;
  Eigen::VectorXd grad(l.policy.meanParameters().size());
  l.policy.setPrecision(Precision::Single);  // the batch passes in float: several times faster
  double lossSum = 0;
  int lossCount = 0;
  for (; done < o.steps; ++done) {
    std::mt19937_64 rng(mixSeed(o.seed, 0x5E7, done));  // each step's batch from its index: resumes exactly
    std::uniform_int_distribution<size_t> pick(0, samples.size() - 1);
    for (int b = 0; b < o.batch; ++b) {
      const long k = samples[pick(rng)];
      l.input(data.observations.col(k), continuation(data, k, l.horizon), x.col(b));
      a.col(b) = data.actions.col(k);
    }
    l.policy.forward(x, mean, logStd);
    const Eigen::MatrixXd diff = mean - a;
    lossSum += diff.cwiseAbs().mean(), ++lossCount;
    grad.setZero();
    l.policy.backwardMean(diff.unaryExpr([](double d) { return double((d > 0) - (d < 0)); }) / double(diff.size()), grad);
    adam.step(l.policy.meanParameters(), grad);
    if (progress && ((done + 1) % 500 == 0 || done + 1 == o.steps)) {
      progress(done + 1, lossSum / lossCount);
      lossSum = 0, lossCount = 0;
    }
  }
}

Eigen::VectorXd trackingWeights(const std::vector<std::string>& names) {
  Eigen::VectorXd w(names.size());
  for (size_t i = 0; i < names.size(); ++i) w[i] = names[i].rfind("root_", 0) == 0 ? 1.0 : 0.2;
  return w;
}

double trackingError(const Llc& l, LocomotionEnv& env, const ExplorationData& data, int pairs, uint64_t seed, TrackingPolicy policy) {
  const std::vector<long> samples = llcSamples(data, l.horizon);
  if (samples.empty()) throw std::invalid_argument("the data has no episode of " + std::to_string(l.horizon) + " steps");
  const Eigen::VectorXd w = trackingWeights(l.observationNames);
  const int n = l.observations();
  std::mt19937_64 rng(mixSeed(seed, 0x7E));
  std::uniform_int_distribution<size_t> pick(0, samples.size() - 1);
  Eigen::VectorXd o(n), a(data.actions.rows());
  Eigen::MatrixXd targets(n, l.horizon);
  double total = 0;
  for (int p = 0; p < pairs; ++p) {
    const long k = samples[pick(rng)];
    const Eigen::MatrixXd g = continuation(data, k, l.horizon);
    env.resetToPose(env.poseFromObservation(data.observations.col(k)), o);
    for (int h = 0; h < l.horizon; ++h) {
      for (int j = 0; j < l.horizon; ++j) targets.col(j) = g.col(std::min(h + j, l.horizon - 1));  // shifted, the last repeated
      switch (policy) {
        case TrackingPolicy::Llc: l.act(o, targets, a); break;
        case TrackingPolicy::RecordedActions: a = data.actions.col(k + h); break;
        case TrackingPolicy::HoldRest: a.setZero(); break;
      }
      env.step(a, o);
      total += (w.array() * (o - g.col(h)).array().abs()).mean();
    }
  }
  return total / (double(pairs) * l.horizon);
}

}  // namespace sparring
