// The lab's env options (EnvOptions) as an imitation env's settings.
#include <cstdlib>
#include <stdexcept>

#include "controllers/locomotion/gait_run.h"
#include "controllers/locomotion/imitation_env.h"

namespace sparring {

std::unique_ptr<ImitationEnv> makeImitationEnv(const std::string& assetsDir, const EnvOptions& o) {
  if (o.character.empty()) throw std::invalid_argument("env 'imitate' needs a character (--character NAME)");
  if (o.reference.empty()) throw std::invalid_argument("env 'imitate' needs a reference cycle (--reference FILE, from sparring-lab gait)");
  if (o.actionRepeat > 1) throw std::invalid_argument("action repeat is for the ODE locomotion envs, not 'imitate'");
  if (!o.task.empty() && o.task != "default")
    throw std::invalid_argument("env 'imitate' has no task '" + o.task + "' (pendulum and the ODE locomotion envs have tasks)");
  ImitationOptions s;
  s.termination = o.evaluation ? parseTermination("none") : parseTermination(o.termination);
  if (o.terminationIterations < 1) throw std::invalid_argument("termination iterations must be at least 1");
  s.termination.iterations = o.terminationIterations;
  if (o.maxSteps > 0) s.maxSteps = o.maxSteps;
  else if (o.evaluation) s.maxSeconds = kImitationEvaluationSeconds;
  if (!o.evaluation) s.maxStepsStart = o.maxStepsStart, s.maxStepsIterations = o.maxStepsIterations;
  s.pushes = parsePushes(o.pushes);
  if (o.pushGrace < 0) throw std::invalid_argument("the push grace must not be negative");
  s.pushes.graceSteps = o.pushGrace;
  s.observation = parseImitationObservation(o.observation);
  if (o.actions != "target" && o.actions != "residual")
    throw std::invalid_argument("env 'imitate' has no '" + o.actions + "' actions (known: target, residual)");
  s.actions = o.actions == "residual" ? ImitationActions::Residual : ImitationActions::Absolute;
  s.residualScale = o.residualScale;
  if (o.taskSpeed == "reference") {
    s.referenceSpeed = true;
  } else if (!o.taskSpeed.empty()) {
    char* end = nullptr;
    s.goal.speed = std::strtod(o.taskSpeed.c_str(), &end);
    if (!end || *end || !(s.goal.speed >= 0 && s.goal.speed <= 20))
      throw std::invalid_argument("task speed '" + o.taskSpeed + "': expected reference or a speed in m/s (0 to 20)");
  }
  Cycle cycle = loadCycle(o.reference);  // before the scene: a missing file is named first
  auto env = std::make_unique<ImitationEnv>(loadGaitScene(assetsDir, o.character), std::move(cycle), o.reference, s);
  env->setStartFrame(o.startFrame);
  return env;
}

}  // namespace sparring
