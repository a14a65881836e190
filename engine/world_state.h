#pragma once
// Everything a World needs to continue bit-identically: each body's pose and
// velocities (with ODE's rotation matrix as well as its quaternion, since ODE keeps
// both and re-deriving one from the other is not bit-exact), the motor targets, the
// step counter (time) and the solver RNG seed. A plain value: copy it, compare it,
// send it. capture() into an existing state reuses its storage.
#include <cstdint>
#include <vector>

namespace sparring {

struct BodyState {
  double position[3];
  double quaternion[4];  // w, x, y, z
  double rotation[12];   // ODE's 3x4 row-major matrix
  double linearVelocity[3];
  double angularVelocity[3];
};

struct WorldState {
  uint64_t stepCount = 0;
  uint32_t solverSeed = 0;
  std::vector<BodyState> bodies;   // scene order: characters, then their bones
  std::vector<double> targets;     // scene order: characters, then their DOFs
};

// FNV-1a over the exact bits: equal hashes mean bit-identical states.
uint64_t hashState(const WorldState& s);

}  // namespace sparring
