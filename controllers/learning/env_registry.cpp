#include <algorithm>
#include <filesystem>
#include <stdexcept>

#include "controllers/learning/env.h"
#include "controllers/learning/locomotion_env.h"
#include "controllers/learning/pendulum_env.h"
#include "controllers/learning/quadratic_env.h"

namespace sparring {

std::vector<std::string> envNames() { return {"pendulum", "quadratic2d", "hopper", "walker2d", "halfcheetah", "humanoid"}; }

std::unique_ptr<Env> makeEnv(const std::string& name, const std::string& assetsDir) {
  if (name == "pendulum") return std::make_unique<PendulumEnv>();
  if (name == "quadratic2d") return std::make_unique<QuadraticEnv>();
  // ODE envs: assets/envs/NAME.json.
  const std::string file = assetsDir + "/envs/" + name + ".json";
  if (name.find('/') == std::string::npos && std::filesystem::exists(file))
    return std::make_unique<LocomotionEnv>(loadLocomotionSpec(file));
  std::string known;
  for (const auto& n : envNames()) known += (known.empty() ? "" : ", ") + n;
  const auto names = envNames();
  if (std::find(names.begin(), names.end(), name) != names.end())  // a shipped env, but not in this folder
    throw std::invalid_argument("no env file " + file + " (assets folder '" + assetsDir +
                                "': set it with --assets or SPARRING_ASSETS)");
  throw std::invalid_argument("unknown environment '" + name + "' (known: " + known + ")");
}

}  // namespace sparring
