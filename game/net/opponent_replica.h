#pragma once
// The opponent predicted the way it decides: a second instance of the boxer's controller,
// for the opponent's boxer, run on this player's predicted state. Each call is one of the
// opponent's control ticks: it continues the plan the opponent had the tick before (its
// newest received plan, or the replica's own plan of the tick before), with the
// opponent's newest command and what the opponent knows of this player's plan, on a
// budget of its own.
#include <span>

#include "controllers/boxer_controller.h"

namespace sparring {

// How a player runs the replica (NetPlayerOptions::replica).
struct ReplicaOptions {
  int evaluations = 8;   // rollouts per replicated opponent tick
  // Optimize every replicated tick again in each prediction (false: keep a tick's
  // replicated targets until the opponent's own plan covers it).
  bool repredict = true;
  // Optimize at most this many opponent ticks past its newest plan, then follow the last
  // replicated plan (0: every tick up to the planned one).
  int ticks = 0;
  bool mean = true;      // predict the search's mean plan, not its best candidate
};

class OpponentReplica {
 public:
  // settings: the opponent's controller settings (the content's, as this player's own).
  // useMean: predict the search's mean plan rather than its best candidate (the opponent's
  // own best candidate comes from random numbers the replica does not have).
  OpponentReplica(const SceneDef& scene, int opponent, ControllerOptions settings, int evaluationsPerTick, bool useMean);

  // The opponent's targets for the tick whose state is `now`; plan() is the plan predicted.
  std::span<const double> act(const WorldState& now, const TargetPlan& before, const BoxerCommand& command,
                              const OpponentModel& us);
  const TargetPlan& plan() const { return plan_; }
  const TickStats& stats() const { return controller_.stats(); }

 private:
  BoxerController controller_;
  bool useMean_;
  TargetPlan plan_;
  std::vector<double> targets_;
};

}  // namespace sparring
