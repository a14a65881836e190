#include "controllers/locomotion/walk_evaluation.h"

#include <stdexcept>

#include "controllers/locomotion/imitation_env.h"

namespace sparring {

int WalkEvaluation::walked() const {
  int n = 0;
  for (const WalkEpisode& e : episodes) n += !e.fell;
  return n;
}

double WalkEvaluation::meanSpeed() const {
  double sum = 0;
  for (const WalkEpisode& e : episodes) sum += e.speed();
  return episodes.empty() ? 0 : sum / episodes.size();
}

double WalkEvaluation::meanRewardPerStep() const {
  double sum = 0;
  for (const WalkEpisode& e : episodes) sum += e.rewardPerStep;
  return episodes.empty() ? 0 : sum / episodes.size();
}

WalkEvaluation evaluateWalking(const PolicyFile& policy, const std::string& assets, const WalkEvaluationOptions& s) {
  if (policy.env != "imitate") throw std::invalid_argument("a walking evaluation needs an imitate policy, not one of '" + policy.env + "'");
  EnvOptions options = policy.envOptions;
  options.evaluation = true;
  options.pushes = s.pushes;
  options.startFrame = -1;
  options.maxSteps = 0;
  auto made = makeImitationEnv(assets, options);
  options.maxSteps = std::max(1, static_cast<int>(s.seconds / made->spec().stepSeconds + 1e-9));
  made = makeImitationEnv(assets, options);
  ImitationEnv& env = *made;
  const EnvSpec& spec = env.spec();
  if (policy.policy.observations() != spec.observations || policy.policy.actions() != spec.actions)
    throw std::invalid_argument("the policy does not fit its imitate env (observation or action size)");
  WalkEvaluation out;
  Eigen::VectorXd obs(spec.observations), x(spec.observations), mean(spec.actions), logStd(spec.actions);
  for (int e = 0; e < s.episodes; ++e) {
    WalkEpisode ep;
    ep.seed = s.seed + e;
    env.reset(ep.seed, obs);
    ep.startFrame = env.referenceFrame();
    const double start = env.forwardPosition();
    double total = 0;
    int steps = 0;
    for (;;) {
      if (policy.normalized) policy.normalizer.normalize(obs, x);
      else x = obs;
      policy.policy.infer(x, mean, logStd);
      const StepResult r = env.step(mean, obs);
      total += r.reward;
      ++steps;
      if (r.done()) {
        ep.fell = r.terminated;
        break;
      }
    }
    ep.seconds = steps * spec.stepSeconds;
    ep.distance = env.forwardPosition() - start;
    ep.rewardPerStep = total / steps;
    out.episodes.push_back(ep);
  }
  return out;
}

}  // namespace sparring
