#include <algorithm>
#include <filesystem>
#include <stdexcept>

#include "controllers/learning/boxer_reach_env.h"
#include "controllers/learning/env.h"
#include "controllers/llc/llc_env.h"
#include "controllers/learning/locomotion_env.h"
#include "controllers/learning/pendulum_env.h"
#include "controllers/learning/quadratic_env.h"
#include "controllers/locomotion/gait_run.h"
#include "controllers/locomotion/imitation_env.h"

namespace sparring {

std::vector<std::string> envNames() {
  return {"pendulum", "quadratic2d", "hopper", "walker2d", "halfcheetah", "humanoid", "imitate", "boxer-reach"};
}

namespace {

std::unique_ptr<Env> makeImitationEnv(const std::string& assetsDir, const EnvOptions& o) {
  if (o.character.empty()) throw std::invalid_argument("env 'imitate' needs a character (--character NAME)");
  if (o.reference.empty()) throw std::invalid_argument("env 'imitate' needs a reference cycle (--reference FILE, from sparring-lab gait)");
  if (o.actionRepeat > 1) throw std::invalid_argument("action repeat is for the ODE locomotion envs, not 'imitate'");
  if (!o.task.empty() && o.task != "default")
    throw std::invalid_argument("env 'imitate' has no task '" + o.task + "' (pendulum and the ODE locomotion envs have tasks)");
  ImitationSettings s;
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

}  // namespace

std::unique_ptr<Env> makeEnv(const std::string& name, const std::string& assetsDir, const EnvOptions& options) {
  if (!options.llc.empty()) {
    Llc llc = loadLlc(options.llc);
    EnvOptions inner = options;
    inner.llc.clear();
    if (inner.actionRepeat == 0) inner.actionRepeat = llc.actionRepeat;
    if (inner.actionRepeat != llc.actionRepeat)
      throw std::invalid_argument(options.llc + " controls every " + std::to_string(llc.actionRepeat) + " env steps, not every " +
                                  std::to_string(inner.actionRepeat) + " (--action-repeat)");
    std::unique_ptr<Env> env = makeEnv(name, assetsDir, inner);
    auto* loco = dynamic_cast<LocomotionEnv*>(env.get());
    if (!loco) throw std::invalid_argument("an LLC drives the ODE locomotion envs, not '" + name + "'");
    env.release();
    return std::make_unique<LlcEnv>(std::unique_ptr<LocomotionEnv>(loco), std::move(llc), options.llc);
  }
  if (options.actionRepeat < 0) throw std::invalid_argument("action repeat must not be negative");
  if (name == "imitate") return makeImitationEnv(assetsDir, options);
  if (options.actions != "target" && options.actions != "torque")
    throw std::invalid_argument("unknown action mode '" + options.actions + "' (known: target, torque)");
  if (options.maxStepsStart > 0 || options.observation != "released" || !options.taskSpeed.empty())
    throw std::invalid_argument("an annealed time limit, observation and task speed are options of env 'imitate', not '" + name + "'");
  if (options.actionRepeat > 1 && (name == "pendulum" || name == "quadratic2d" || name == "boxer-reach"))
    throw std::invalid_argument("action repeat is for the ODE locomotion envs, not '" + name + "'");
  if (options.pushes != "off" && name != "imitate")
    throw std::invalid_argument("random pushes are for env 'imitate', not '" + name + "'");
  if (name == "pendulum") {
    if (!options.task.empty() && options.task != "default" && options.task != "thesis")
      throw std::invalid_argument("unknown pendulum task '" + options.task + "' (known: default, thesis)");
    return std::make_unique<PendulumEnv>(options.task == "thesis" ? PendulumEnv::Task::Thesis : PendulumEnv::Task::Gymnasium);
  }
  const bool locomotion = name == "hopper" || name == "walker2d" || name == "halfcheetah" || name == "humanoid";
  if (!options.task.empty() && options.task != "default" && !locomotion)
    throw std::invalid_argument("env '" + name + "' has no task '" + options.task + "' (pendulum and the ODE locomotion envs have tasks)");
  if (options.actions == "torque" && name == "quadratic2d")
    throw std::invalid_argument("env '" + name + "' has no torque actions (the ODE locomotion envs have)");
  if (name == "quadratic2d") return std::make_unique<QuadraticEnv>();
  if (name == "boxer-reach") {
    if (options.actions == "torque") throw std::invalid_argument("env 'boxer-reach' has no torque actions (its actions are target angles)");
    return std::make_unique<BoxerReachEnv>(assetsDir + "/scenes/ring.json", options.maxSteps);
  }
  // ODE envs: assets/envs/NAME.json.
  const std::string file = assetsDir + "/envs/" + name + ".json";
  if (name.find('/') == std::string::npos && std::filesystem::exists(file)) {
    LocomotionSpec spec = loadLocomotionSpec(file);
    if (options.actionRepeat > 1) {  // the same episode length in seconds
      spec.maxSteps = std::max(1, spec.maxSteps / options.actionRepeat);
      spec.frameSkip *= options.actionRepeat;
    }
    if (options.maxSteps > 0) spec.maxSteps = options.maxSteps;
    spec.torqueActions = options.actions == "torque";
    spec.task = parseLocomotionTask(options.task);
    return std::make_unique<LocomotionEnv>(spec);
  }
  std::string known;
  for (const auto& n : envNames()) known += (known.empty() ? "" : ", ") + n;
  const auto names = envNames();
  if (std::find(names.begin(), names.end(), name) != names.end())  // a shipped env, but not in this folder
    throw std::invalid_argument("no env file " + file + " (assets folder '" + assetsDir +
                                "': set it with --assets or SPARRING_ASSETS)");
  throw std::invalid_argument("unknown environment '" + name + "' (known: " + known + ")");
}

void Env::restore(const EnvSnapshot&) {
  throw std::invalid_argument("env '" + spec().name + "' cannot continue from a snapshot (the ODE locomotion envs can)");
}

int exploreActionRepeat(double stepSeconds) {
  if (!(stepSeconds > 0)) return 1;  // an env without physical time: every step
  return std::clamp(static_cast<int>(std::min(1.0 / stepSeconds / 10.0, 1e6)), 1, 1000000);
}

}  // namespace sparring
