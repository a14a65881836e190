#include "game/net/wire_commands.h"

#include <algorithm>
#include <cmath>

namespace sparring {

net::PlanWire planToWire(const TargetPlan& plan, uint32_t tick) {
  net::PlanWire w;
  if (plan.empty()) return w;
  w.present = true;
  w.tick = tick;
  w.knotTicks = static_cast<uint8_t>(plan.knotTicks);
  w.phase = static_cast<uint8_t>(plan.phase);
  w.previous = plan.previous;
  w.origin = plan.origin;
  w.knots.assign(plan.knots.data(), plan.knots.data() + plan.knots.size());
  return w;
}

TargetPlan planFromWire(const net::PlanWire& w) {
  TargetPlan p;
  if (!w.present) return p;
  p.previous = w.previous;
  p.origin = w.origin;
  p.knots = Eigen::Map<const Eigen::VectorXd>(w.knots.data(), static_cast<Eigen::Index>(w.knots.size()));
  p.knotTicks = w.knotTicks;
  p.phase = w.phase;
  return p;
}

net::CommandWire commandToWire(const BoxerCommand& c) {
  net::CommandWire w;
  w.type = static_cast<uint8_t>(c.type);
  w.hand = c.hand == 1 ? 1 : 0;
  w.targetBone = std::clamp(c.targetBone, -1, 255);
  for (int k = 0; k < 3; ++k) {
    const double steps = std::isfinite(c.point[k]) ? std::round(c.point[k] / net::kCommandStep) : 0.0;
    w.point[k] = static_cast<int32_t>(std::clamp(steps, double(-net::kCommandRange), double(net::kCommandRange)));
  }
  return w;
}

BoxerCommand commandFromWire(const net::CommandWire& w, int targetBones) {
  BoxerCommand c;
  c.type = static_cast<CommandType>(std::min<uint8_t>(w.type, 3));
  c.hand = w.hand == 1 ? 1 : 0;
  c.targetBone = w.targetBone;
  for (int k = 0; k < 3; ++k) c.point[k] = w.point[k] * net::kCommandStep;
  if (c.type == CommandType::Punch && (c.targetBone < 0 || c.targetBone >= targetBones)) return BoxerCommand::ready();
  if (c.type != CommandType::Punch) c.targetBone = -1;
  return c;
}

}  // namespace sparring
