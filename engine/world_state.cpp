#include "engine/world_state.h"

#include <cstring>

namespace sparring {

namespace {
void mix(uint64_t& h, const void* data, size_t bytes) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < bytes; ++i) h = (h ^ p[i]) * 1099511628211ull;
}
}  // namespace

uint64_t hashState(const WorldState& s) {
  uint64_t h = 14695981039346656037ull;
  mix(h, &s.stepCount, sizeof s.stepCount);
  mix(h, &s.solverSeed, sizeof s.solverSeed);
  for (const auto& b : s.bodies) {
    mix(h, b.position, sizeof b.position);
    mix(h, b.quaternion, sizeof b.quaternion);
    mix(h, b.rotation, sizeof b.rotation);
    mix(h, b.linearVelocity, sizeof b.linearVelocity);
    mix(h, b.angularVelocity, sizeof b.angularVelocity);
  }
  if (!s.targets.empty()) mix(h, s.targets.data(), s.targets.size() * sizeof(double));
  return h;
}

}  // namespace sparring
