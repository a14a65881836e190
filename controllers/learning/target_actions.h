#pragma once
// The ODE envs' action convention: one value per DOF in [-1, 1] (a non-finite one
// counts as 0) is the P-controller's target angle; 0 is the ready pose, +-1 the joint's
// limits, linear in between on each side.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <vector>

namespace sparring {

inline double unitAction(double a) { return std::isfinite(a) ? std::clamp(a, -1.0, 1.0) : 0.0; }
inline double targetAngle(double a, double ready, double lo, double hi) { return ready + a * (a >= 0 ? hi - ready : ready - lo); }

// Every DOF's target for an action into targets (sized to the DOFs); returns the
// clipped action's squared norm, the control cost the envs charge.
inline double actionTargets(const Eigen::Ref<const Eigen::VectorXd>& action, const std::vector<double>& ready,
                            const std::vector<double>& lo, const std::vector<double>& hi, std::vector<double>& targets) {
  double control = 0;
  for (size_t d = 0; d < targets.size(); ++d) {
    const double a = unitAction(action[static_cast<Eigen::Index>(d)]);
    control += a * a;
    targets[d] = targetAngle(a, ready[d], lo[d], hi[d]);
  }
  return control;
}

}  // namespace sparring
