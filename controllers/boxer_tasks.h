#pragma once
// The boxer's benchmark tasks as data a benchmark, a landscape and an RL env share.
#include <Eigen/Core>
#include <functional>

#include "engine/character_def.h"

namespace sparring {

// A point for `hand` (0 left, 1 right) to reach, from uniform draws u() in [0, 1): in
// front of the character (it faces +x, standing at its own origin), 0.3-0.55 m from
// the shoulder, at chest to head height, not across the body's midline.
Eigen::Vector3d drawReachTarget(const CharacterDef& boxer, int hand, const std::function<double()>& u);

inline constexpr double kReachTolerance = 0.05;  // m: a reach succeeds within this of the target
inline constexpr int kReachTicks = 30;           // control ticks a reach may take (1 s at 30 Hz)

}  // namespace sparring
