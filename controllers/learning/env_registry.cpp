#include <stdexcept>

#include "controllers/learning/env.h"
#include "controllers/learning/pendulum_env.h"
#include "controllers/learning/quadratic_env.h"

namespace sparring {

std::vector<std::string> envNames() { return {"pendulum", "quadratic2d"}; }

std::unique_ptr<Env> makeEnv(const std::string& name, const std::string& assetsDir) {
  (void)assetsDir;  // the ODE characters will come from here
  if (name == "pendulum") return std::make_unique<PendulumEnv>();
  if (name == "quadratic2d") return std::make_unique<QuadraticEnv>();
  std::string known;
  for (const auto& n : envNames()) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown environment '" + name + "' (known: " + known + ")");
}

}  // namespace sparring
