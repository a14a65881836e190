#pragma once
// A boxer's plan and command as the protocol carries them (net/messages.h), and back.
#include <cstdint>

#include "controllers/boxer_command.h"
#include "controllers/target_spline.h"
#include "net/messages.h"

namespace sparring {

net::PlanWire planToWire(const TargetPlan& plan, uint32_t tick);
TargetPlan planFromWire(const net::PlanWire& wire);

// The point rounds to net::kCommandStep and is clamped to the wire's range.
net::CommandWire commandToWire(const BoxerCommand& command);
// A punch at a bone the punched boxer does not have (`targetBones` of them) is no
// command: a hostile peer's bone index never reaches a controller.
BoxerCommand commandFromWire(const net::CommandWire& wire, int targetBones);

}  // namespace sparring
