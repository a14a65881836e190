#pragma once
// The ODE envs' action convention: one value per DOF in [-1, 1] (a non-finite one
// counts as 0) is the P-controller's target angle; 0 is the ready pose, +-1 the joint's
// limits, linear in between on each side.
#include <algorithm>
#include <cmath>

namespace sparring {

inline double unitAction(double a) { return std::isfinite(a) ? std::clamp(a, -1.0, 1.0) : 0.0; }
inline double targetAngle(double a, double ready, double lo, double hi) { return ready + a * (a >= 0 ? hi - ready : ready - lo); }

}  // namespace sparring
