#pragma once
// Controller benchmark scenarios with fixed seeds, shared by `sparring-bench` and
// the tests (which run them at small budgets and assert on the outcomes).
#include <map>
#include <string>
#include <vector>

#include "controllers/boxer_command.h"
#include "controllers/boxer_settings.h"
#include "controllers/target_spline.h"
#include "engine/world_state.h"
#include "controllers/landscape/objective.h"
#include "engine/scene_def.h"
#include "game/commander.h"
#include "game/content.h"

namespace sparring {

struct ScenarioOptions {
  SceneDef scene;                 // two boxers (the ring)
  MatchRules rules;               // the tick rate and the damage rule
  ControllerOptions settings;    // budget, optimizer, planning model...
  int threads = 2;
  int trials = 20;
  uint64_t seed = 1;
  double speed = 0;               // > 0: per-tick deadline from the game speed (see applyGameSpeed)
  double duelSeconds = 60;
  CommanderKind commander = CommanderKind::Ai;  // the duel's commanders
};

// The scene, rules and controller settings of the content, the rest at its defaults.
ScenarioOptions scenarioConfig(const Content& content);

// At game speed s a control tick gets (1 / tick_hz) / s of wall time; with both
// boxers' controllers in one process each gets half of it.
void applyGameSpeed(ControllerOptions& s, double speed, int controllersInProcess = 2);

struct ScenarioResult {
  std::string name;
  int trials = 0, successes = 0;
  double medianTime = 0;                  // seconds of simulated time to success (successful trials)
  double evaluationsPerTick = 0;          // mean
  double tickMsP50 = 0, tickMsP99 = 0;    // controller wall time per tick
  std::map<std::string, double> extra;    // scenario-specific figures
  double successRate() const { return trials ? double(successes) / trials : 0; }
};

ScenarioResult runReach(const ScenarioOptions& c);      // hand within 5 cm within 1 s
ScenarioResult runPunch(const ScenarioOptions& c);      // damaging hit on a passive opponent within 1.5 s
ScenarioResult runGuard(const ScenarioOptions& c);      // scripted punches blocked (vs. a ready stance)
ScenarioResult runDuel(const ScenarioOptions& c);       // AI commander vs AI commander
ScenarioResult runThroughput(const ScenarioOptions& c); // rollouts/s, ticks/s, raw steps/s

// The reach task as a landscape (`sparring-lab landscape --env boxer-reach`): the
// parameters are the MPC's spline knots for red's first reach trial (its left hand to a
// point drawn from c.seed as runReach does) from the settled ready stance, the cost the
// MPC's own rollout cost. Centre: holding the current targets; a unit slice coordinate
// moves the knots by the tick's sigma per element (RMS), the MPC's own scale.
LandscapeProblem reachLandscape(const ScenarioOptions& c);
// What that landscape is made of: the MPC (self 0, these settings) at this start with
// this command, planning around holding still (`hold`). Tests compare the two.
struct ReachOptions {
  WorldState start;
  BoxerCommand command;
  ControllerOptions settings;
  TargetPlan hold;
};
ReachOptions reachSetup(const ScenarioOptions& c);

}  // namespace sparring
