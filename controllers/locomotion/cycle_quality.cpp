#include "controllers/locomotion/cycle_quality.h"

#include <algorithm>
#include <cmath>

namespace sparring {

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double angleChange(const CycleFrame& a, const CycleFrame& b) {
  double sum = 0;
  for (size_t k = 0; k < a.boneRotation.size(); ++k) sum += std::pow(a.boneRotation[k].angularDistance(b.boneRotation[k]), 2);
  return std::sqrt(sum / std::max<size_t>(1, a.boneRotation.size()));
}

double effectorChange(const CycleFrame& a, const CycleFrame& b) {
  double sum = 0;
  for (size_t k = 0; k < a.effectorPosition.size(); ++k) sum += (a.effectorPosition[k] - b.effectorPosition[k]).squaredNorm();
  return std::sqrt(sum / std::max<size_t>(1, a.effectorPosition.size()));
}

}  // namespace

CycleClosure cycleClosure(const Cycle& cycle) {
  CycleClosure c;
  const auto& f = cycle.frames;
  if (f.size() < 2) return c;
  std::vector<double> angles, effectors;
  for (size_t k = 0; k + 1 < f.size(); ++k) {
    angles.push_back(angleChange(f[k], f[k + 1]));
    effectors.push_back(effectorChange(f[k], f[k + 1]));
  }
  c.medianStepAngle = median(angles);
  c.medianStepEffector = median(effectors);
  c.closingAngle = angleChange(f.back(), f.front());
  c.closingEffector = effectorChange(f.back(), f.front());
  return c;
}

double OracleRun::secondsUp() const { return steps * stepSeconds; }

OracleRun replayReference(const SceneDef& scene, const Cycle& cycle, int startFrame, int maxSteps, ImitationOptions settings) {
  settings.actions = ImitationActions::Residual;
  settings.termination = parseTermination("none");
  settings.pushes.enabled = false;
  settings.maxStepsStart = 0;
  settings.maxSeconds = 0;
  settings.maxSteps = maxSteps;
  ImitationEnv env(scene, cycle, "(reference)", settings);
  env.setStartFrame(startFrame);
  Eigen::VectorXd obs(env.spec().observations);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(env.spec().actions);
  env.reset(0, obs);
  OracleRun run;
  run.startFrame = startFrame;
  run.stepSeconds = env.spec().stepSeconds;
  const int cycleLength = static_cast<int>(cycle.frames.size());
  double total = 0, firstCycle = 0;
  for (;;) {
    const StepResult r = env.step(zero, obs);
    ++run.steps;
    total += r.reward;
    if (run.steps <= cycleLength) firstCycle += r.reward;
    if (r.done()) {
      run.fell = r.terminated;
      break;
    }
  }
  run.rewardPerStep = total / run.steps;
  run.firstCycleRewardPerStep = firstCycle / std::min(run.steps, cycleLength);
  return run;
}

}  // namespace sparring
