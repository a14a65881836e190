#include "controllers/envs/env_registry.h"

#include <algorithm>
#include <filesystem>
#include <stdexcept>

#include "controllers/learning/boxer_reach_env.h"
#include "controllers/learning/locomotion_env.h"
#include "controllers/learning/pendulum_env.h"
#include "controllers/learning/quadratic_env.h"
#include "controllers/llc/llc_env.h"
#include "controllers/locomotion/imitation_env.h"

namespace sparring {

std::vector<std::string> envNames() {
  return {"pendulum", "quadratic2d", "hopper", "walker2d", "halfcheetah", "humanoid", "imitate", "boxer-reach"};
}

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

}  // namespace sparring
