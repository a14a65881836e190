#pragma once
// The match's clock as everyone steps it: control ticks over physics steps. The rules
// own the tick rate (tick_hz in assets/rules/match.json, game/match_rules.h); here are
// only its default and the one conversion every stepper uses.
#include <algorithm>
#include <cmath>

namespace sparring {

inline constexpr int kDefaultTickHz = 30;

// Physics steps per control tick for a world stepping every `timestep` seconds (at least one).
inline int physicsStepsPerTick(double tickHz, double timestep) {
  return std::max(1, static_cast<int>(std::lround(1.0 / (tickHz * timestep))));
}

}  // namespace sparring
