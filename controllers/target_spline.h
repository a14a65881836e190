#pragma once
// The MPC's action parameterization: per DOF a cubic spline of target angles.
//
// Knots sit at fixed times spaced knotTicks control ticks apart (H/3: 6 ticks for a
// 0.6 s horizon at 30 Hz). A plan holds two knots at or before now (`previous`,
// `origin`, fixed: they shape the targets being executed now) and the three knots
// after them (`knots`, the optimized parameters: 3 x dofs, point-major, knots[k * dofs
// + d]); `phase` is the number of ticks from `origin` to now. Between knots the curve
// is a cubic Hermite segment with Catmull-Rom tangents; past the last knot, phantom
// knots repeat it, so the plan settles there. The curve is linear in the parameters,
// evaluated targets are clamped to the joint limits, and the parameters are
// box-bounded by them in the optimizer.
//
// Time is measured in ticks, so shifting a plan by one tick (phase + 1, and every
// knotTicks ticks a knot moving into the past) leaves the curve exactly as it was: an
// unchanged plan continues bit for bit, and the executed targets are continuous.
#include <Eigen/Core>
#include <span>
#include <vector>

namespace sparring {

constexpr int kSplineKnots = 3;

struct TargetPlan {
  std::vector<double> previous, origin;  // dofs each
  Eigen::VectorXd knots;                 // 3 * dofs parameters
  int knotTicks = 6;
  int phase = 0;                         // 0 <= phase < knotTicks

  int dofs() const { return static_cast<int>(origin.size()); }
  bool empty() const { return origin.empty(); }
  int horizonTicks() const { return kSplineKnots * knotTicks; }
};

// Targets `ticks` ticks from now (may be fractional), with the given knot parameters
// in place of plan.knots, clamped to [lo, hi].
void evaluatePlan(const TargetPlan& plan, const Eigen::Ref<const Eigen::VectorXd>& knots, double ticks,
                  std::span<const double> lo, std::span<const double> hi, std::span<double> out);
inline void evaluatePlan(const TargetPlan& plan, double ticks, std::span<const double> lo,
                         std::span<const double> hi, std::span<double> out) {
  evaluatePlan(plan, plan.knots, ticks, lo, hi, out);
}

// The same curve, seen one tick later.
TargetPlan shiftPlan(const TargetPlan& plan);

// A plan that holds the given targets.
TargetPlan holdPlan(std::span<const double> targets, int knotTicks);

}  // namespace sparring
