#include "game/net/opponent_replica.h"

namespace sparring {

namespace {

ControllerOptions replicaSettings(ControllerOptions s, int evaluationsPerTick) {
  s.evaluationsPerTick = evaluationsPerTick;
  s.deadlineSeconds = 0;  // a budget of evaluations: the prediction is the same on every machine
  s.seed += 7919;         // its own random stream (unless both draw theirs per tick: seedPerTick)
  return s;
}

}  // namespace

OpponentReplica::OpponentReplica(const SceneDef& scene, int opponent, ControllerOptions settings, int evaluationsPerTick,
                                 bool useMean)
    : controller_(scene, opponent, replicaSettings(std::move(settings), evaluationsPerTick), 1), useMean_(useMean) {}

std::span<const double> OpponentReplica::act(const WorldState& now, const TargetPlan& before, const BoxerCommand& command,
                                             const OpponentModel& us) {
  controller_.setPlan(before);
  controller_.setCommand(command);
  const std::span<const double> best = controller_.tick(now, us);
  if (!useMean_) {
    plan_ = controller_.plan();
    return best;
  }
  plan_ = controller_.meanPlan();
  targets_.resize(best.size());
  evaluatePlan(plan_, 1, controller_.lowerLimits(), controller_.upperLimits(), targets_);
  return targets_;
}

}  // namespace sparring
