#pragma once
// The world state on the wire. Per body: position as float32, orientation as the
// "smallest three" of its unit quaternion (int16 each), velocities as int16 fixed
// point (linear 1 mm/s steps up to 32 m/s, angular 5 mrad/s steps up to 163 rad/s);
// targets as angles (1e-4 rad). 31 bytes a body instead of 104 (or 200 with ODE's
// rotation matrix). Decoding derives the rotation matrix from the quaternion the way
// ODE does, so a decoded state is a complete, valid WorldState.
#include <optional>

#include "engine/world_state.h"
#include "net/stream.h"

namespace sparring::net {

struct Shape;

template <class Stream>
bool serializeState(Stream& s, WorldState& state, const Shape& shape);

// What a round trip through the wire does to a state (the server applies it to its
// own state every tick); none if the state does not encode (a non-finite value, a
// position beyond float range, a quaternion of length zero).
std::optional<WorldState> quantizeState(const WorldState& exact, const Shape& shape);

// Largest differences between two states of one scene: the resync error.
struct StateError {
  double position = 0;         // m
  double orientation = 0;      // rad
  double linearVelocity = 0;   // m/s
  double angularVelocity = 0;  // rad/s
  double target = 0;           // rad
};
StateError stateError(const WorldState& a, const WorldState& b);
// The largest position difference (m) over bodies [first, first + count) that both hold:
// one character's share of stateError().position.
double worstPositionError(const WorldState& a, const WorldState& b, size_t first, size_t count);

}  // namespace sparring::net
