#include "controllers/learning/env.h"

#include <algorithm>
#include <stdexcept>

namespace sparring {

void Env::restore(const EnvSnapshot&) {
  throw std::invalid_argument("env '" + spec().name + "' cannot continue from a snapshot (the ODE locomotion envs can)");
}

int exploreActionRepeat(double stepSeconds) {
  if (!(stepSeconds > 0)) return 1;  // an env without physical time: every step
  return std::clamp(static_cast<int>(std::min(1.0 / stepSeconds / 10.0, 1e6)), 1, 1000000);
}

}  // namespace sparring
