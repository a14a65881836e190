#include "controllers/landscape/objective.h"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "controllers/envs/env_registry.h"
#include "controllers/learning/policy_file.h"

namespace sparring {

namespace {

// Decides an action from the step index and the observation.
using ActFn = std::function<void(int step, const Eigen::VectorXd& obs, Eigen::VectorXd& action)>;

bool stateFinite(const Env& env) {
  for (double v : env.state())
    if (!std::isfinite(v)) return false;
  return true;
}

// Mean return over the settings' K episodes of `horizon` steps. The env's own time
// limit is ignored (the horizon is the landscape's); a termination ends the episode
// only with early termination on, or when the state is no longer finite.
class EpisodeObjective : public Objective {
 public:
  EpisodeObjective(const EpisodeOptions& s, int horizon) : s_(s), horizon_(horizon) {
    env_ = makeEnv(s.env, s.assets, s.options);
    obs_.resize(env_->spec().observations);
    action_.resize(env_->spec().actions);
  }
  double meanReturn(const ActFn& act) {
    double total = 0;
    for (int k = 0; k < s_.episodes; ++k) {
      env_->reset(mixSeed(s_.seed, 0x1A4D, k), obs_);
      for (int t = 0; t < horizon_; ++t) {
        act(t, obs_, action_);
        const StepResult r = env_->step(action_, obs_);
        total += r.reward;
        if (r.terminated && (s_.earlyTermination || !stateFinite(*env_))) break;
      }
    }
    return total / s_.episodes;
  }
  const EnvSpec& spec() const { return env_->spec(); }

 protected:
  EpisodeOptions s_;
  int horizon_;
  std::unique_ptr<Env> env_;
  Eigen::VectorXd obs_, action_;
};

// The env's spec and the episode length, checking the settings.
struct Probe {
  EnvSpec spec;
  int horizon = 0;
};
Probe probe(const EpisodeOptions& s) {
  if (s.horizon < 0) throw std::invalid_argument("the horizon must be at least 1 step");
  if (s.episodes < 1) throw std::invalid_argument("episodes per point must be at least 1");
  const auto env = makeEnv(s.env, s.assets, s.options);
  return {env->spec(), s.horizon > 0 ? s.horizon : env->spec().maxSteps};
}

class TrajectoryObjective : public EpisodeObjective {
 public:
  using EpisodeObjective::EpisodeObjective;
  double cost(const Eigen::VectorXd& x) override {
    const int a = spec().actions;
    return -meanReturn([&](int t, const Eigen::VectorXd&, Eigen::VectorXd& out) { out = x.segment(t * a, a); });
  }
};

class LinearPolicyObjective : public EpisodeObjective {
 public:
  using EpisodeObjective::EpisodeObjective;
  double cost(const Eigen::VectorXd& x) override {
    const int o = spec().observations, a = spec().actions;
    const Eigen::Map<const Eigen::MatrixXd> w(x.data(), a, o);
    const Eigen::Map<const Eigen::VectorXd> b(x.data() + a * o, a);
    return -meanReturn([&](int, const Eigen::VectorXd& obs, Eigen::VectorXd& out) { out.noalias() = w * obs + b; });
  }
};

class PolicyFileObjective : public EpisodeObjective {
 public:
  PolicyFileObjective(const EpisodeOptions& s, int horizon, const PolicyFile& file)
      : EpisodeObjective(s, horizon), file_(file) {
    x_.resize(spec().observations);
    mean_.resize(spec().actions);
    logStd_.resize(spec().actions);
  }
  double cost(const Eigen::VectorXd& x) override {
    file_.policy.meanParameters() = x;
    return -meanReturn([&](int, const Eigen::VectorXd& obs, Eigen::VectorXd& out) {
      if (file_.normalized) file_.normalizer.normalize(obs, x_);
      else x_ = obs;
      file_.policy.infer(x_, mean_, logStd_);
      out = mean_;
    });
  }

 private:
  PolicyFile file_;
  Eigen::VectorXd x_, mean_, logStd_;
};

class PendulumGainObjective : public EpisodeObjective {
 public:
  using EpisodeObjective::EpisodeObjective;
  double cost(const Eigen::VectorXd& x) override {
    return -meanReturn([&](int, const Eigen::VectorXd& obs, Eigen::VectorXd& out) {
      out[0] = x[0] * std::atan2(obs[1], obs[0]);  // the angle from (cos, sin), in (-pi, pi]
    });
  }
};

double scaleFor(const Eigen::VectorXd& center, double unitElement) {
  // Directions are unit vectors; a unit coordinate moves as far as the parameters'
  // own norm (as Li et al. scale them), or, around zero, sqrt(n) unit elements.
  const double norm = center.norm();
  return norm > 0 ? norm : unitElement * std::sqrt(static_cast<double>(center.size()));
}

// What every env problem shares; the caller adds its objective's factory.
LandscapeProblem episodeProblem(const char* kind, const EpisodeOptions& s, int horizon, Eigen::VectorXd center,
                                double unitElement) {
  LandscapeProblem p;
  p.kind = kind;
  p.env = s.env;
  p.horizon = horizon;
  p.dimension = static_cast<int>(center.size());
  p.scale = scaleFor(center, unitElement);
  p.center = std::move(center);
  return p;
}

template <class O>
std::function<std::unique_ptr<Objective>()> factory(const EpisodeOptions& s, int horizon) {
  return [s, horizon] { return std::make_unique<O>(s, horizon); };
}

}  // namespace

LandscapeProblem trajectoryProblem(const EpisodeOptions& s) {
  const Probe e = probe(s);
  LandscapeProblem p = episodeProblem("trajectory", s, e.horizon, Eigen::VectorXd::Zero(e.horizon * e.spec.actions),
                                      0.5 * (e.spec.high - e.spec.low).maxCoeff());
  p.makeObjective = factory<TrajectoryObjective>(s, e.horizon);
  return p;
}

LandscapeProblem linearPolicyProblem(const EpisodeOptions& s) {
  const Probe e = probe(s);
  LandscapeProblem p =
      episodeProblem("linear-policy", s, e.horizon, Eigen::VectorXd::Zero(e.spec.actions * (e.spec.observations + 1)), 1.0);
  p.makeObjective = factory<LinearPolicyObjective>(s, e.horizon);
  return p;
}

LandscapeProblem policyFileProblem(const EpisodeOptions& given, const std::string& policyFile) {
  const PolicyFile file = loadPolicy(policyFile);
  EpisodeOptions s = given;
  if (s.env.empty()) s.env = file.env;
  if (s.env != file.env)
    throw std::invalid_argument("the policy " + policyFile + " was trained on '" + file.env + "', not '" + s.env + "'");
  s.options.character = file.envOptions.character;
  s.options.reference = file.envOptions.reference;
  const Probe e = probe(s);
  if (e.spec.observations != file.policy.observations() || e.spec.actions != file.policy.actions())
    throw std::invalid_argument("the policy " + policyFile + " does not fit env '" + s.env + "' (observations or actions differ)");
  LandscapeProblem p = episodeProblem("policy", s, e.horizon, file.policy.meanParameters(), 1.0);
  const int horizon = e.horizon;
  p.makeObjective = [s, horizon, file] { return std::make_unique<PolicyFileObjective>(s, horizon, file); };
  return p;
}

LandscapeProblem pendulumGainProblem(const EpisodeOptions& s) {
  if (s.env != "pendulum") throw std::invalid_argument("the gain sweep is the pendulum's (--env pendulum)");
  const int horizon = probe(s).horizon;
  LandscapeProblem p = episodeProblem("pendulum-gain", s, horizon, Eigen::VectorXd::Zero(1), 1.0);
  p.makeObjective = factory<PendulumGainObjective>(s, horizon);
  return p;
}

}  // namespace sparring
