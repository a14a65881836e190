#include "controllers/target_spline.h"

#include <algorithm>
#include <cmath>

namespace sparring {

void evaluatePlan(const TargetPlan& plan, const Eigen::Ref<const Eigen::VectorXd>& knots, double ticks,
                  std::span<const double> lo, std::span<const double> hi, std::span<double> out) {
  const int dofs = plan.dofs();
  // u: knot intervals since `origin`; knot index i sits at u = i (previous: -1, origin:
  // 0, knots 1..3, phantoms after).
  // Integer tick counts give the same segment and fraction however the plan was shifted.
  const double total = std::max(0.0, plan.phase + ticks);
  const int seg = static_cast<int>(std::floor(total / plan.knotTicks));
  const double s = (total - static_cast<double>(seg) * plan.knotTicks) / plan.knotTicks, s2 = s * s, s3 = s2 * s;
  const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
  for (int d = 0; d < dofs; ++d) {
    auto value = [&](int i) {
      if (i < 0) return plan.previous[d];
      if (i == 0) return plan.origin[d];
      return knots[(std::min(i, kSplineKnots) - 1) * dofs + d];
    };
    auto tangent = [&](int i) { return 0.5 * (value(i + 1) - value(i - 1)); };
    const double v = h00 * value(seg) + h10 * tangent(seg) + h01 * value(seg + 1) + h11 * tangent(seg + 1);
    out[d] = std::clamp(v, lo[d], hi[d]);
  }
}

TargetPlan shiftPlan(const TargetPlan& plan) {
  TargetPlan out = plan;
  if (++out.phase < out.knotTicks) return out;
  // The first future knot becomes the origin; a phantom (the last knot) joins the end.
  const int dofs = plan.dofs();
  out.phase = 0;
  out.previous = plan.origin;
  for (int d = 0; d < dofs; ++d) out.origin[d] = plan.knots[d];
  for (int k = 0; k + 1 < kSplineKnots; ++k) out.knots.segment(k * dofs, dofs) = plan.knots.segment((k + 1) * dofs, dofs);
  return out;
}

TargetPlan holdPlan(std::span<const double> targets, int knotTicks) {
  TargetPlan p;
  p.knotTicks = knotTicks;
  p.previous.assign(targets.begin(), targets.end());
  p.origin = p.previous;
  const int dofs = p.dofs();
  p.knots.resize(kSplineKnots * dofs);
  for (int k = 0; k < kSplineKnots; ++k)
    for (int d = 0; d < dofs; ++d) p.knots[k * dofs + d] = targets[d];
  return p;
}

}  // namespace sparring
