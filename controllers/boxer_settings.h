#pragma once
// The boxer controller's settings (assets/controllers/boxer.json) and the damage rule
// it shares with the match (assets/rules/match.json).
#include <string>
#include <vector>

#include "controllers/hits.h"
#include "controllers/optimizer.h"
#include "engine/character_def.h"
#include "controllers/tick_clock.h"

namespace sparring {

struct CostWeights {
  double pose = 1.0;                   // sum of w_d (angle - ready)^2 / dofs
  std::vector<double> poseDof;         // per-DOF weights (filled for the character; default 1)
  double move = 30.0;                  // |hand - target|^2
  double guard = 30.0;                 // both hands to the guard points
  double punchDistance = 30.0;         // |hand - target|^2 until the hit
  double punchMiss = 10.0;             // once per rollout without a damaging hit
  double effort = 0.2;                 // sum of (target change per tick)^2
};

struct PlanningModel {
  double rateHz = 60;                  // physics rate inside rollouts
  int solverIterations = 20;
};

// Plan commitment: a plan, once sent, is what the boxer goes on to do over the ticks a
// peer predicts from it, unless a command change releases it. A sampling MPC otherwise
// keeps whichever candidate is cheapest by any margin, so its plan random-walks from tick
// to tick and a plan that reached a peer says little about what the boxer does next.
enum class CommitmentMode {
  Off,        // today's controller, bit for bit
  Deviation,  // a cost on the candidate's target deviation from the continued plan over `ticks`
  Margin,     // keep the continued plan unless the best is `margin` of its cost cheaper
  Freeze,     // the knots that shape the next `ticks` ticks stay the continued plan's
};
CommitmentMode parseCommitmentMode(const std::string& name);  // "off", "deviation", "margin", "freeze"
const char* commitmentModeName(CommitmentMode m);

struct CommitmentOptions {
  CommitmentMode mode = CommitmentMode::Off;
  // The ticks a peer predicts from an older plan: about a round trip and a half (at the
  // wan link, 100 ms each way, 9 ticks of 30 Hz).
  int ticks = 9;
  // A networked player sets `ticks` from the link instead: one more than the ticks it
  // predicts the opponent past the opponent's newest plan (a peer on a like link
  // predicts this player as far), so the commitment covers what the peer cannot see.
  bool followLink = false;
  double weight = 10;         // Deviation: cost per rad^2 of target change, summed over DOFs and ticks
  double margin = 0.1;        // Margin: the share of the continued plan's cost a switch must save
  // A command target that moves further than this from one tick to the next releases the
  // commitment (a drag moves it a few cm a tick and does not; a new target does).
  double releaseMeters = 0.1;
  // While committed, each knot's sampled steps shrink by the share of its influence that
  // lies past the committed ticks, so the search spends its candidates on what it is
  // free to change.
  bool shapeSearch = false;
  // On a release a candidate of the first generation puts the commanded hand (a guard:
  // both) at its target by inverse kinematics (controllers/arm_reach.h), so that the plan
  // held from then on already heads there.
  bool reachSeed = false;
  // A punch's plan is held once it lands (its rollout predicts the damaging hit) or this
  // many ticks after the command, whichever comes first: until then the search for a
  // landing plan is free.
  int punchSearchTicks = 0;
  bool on() const { return mode != CommitmentMode::Off; }
};
// "off", or e.g. "deviation 9 ticks weight 10, release 0.1 m": for reports.
std::string describeCommitment(const CommitmentOptions& c);

struct ControllerOptions {
  double horizon = 0.6;                // s
  // Not in the settings file: the match rules own these two, and whoever owns the
  // match (loadContent(), MatchCore, a client after Welcome) sets them.
  double tickHz = kDefaultTickHz;
  DamageRule damage;
  OptimizerKind optimizer = OptimizerKind::CmaEs;
  int population = 15;
  double sigma = 0.1745;               // rad (10 deg), initial step size each tick (ready, move, guard)
  // A punch wants wide exploration, a reach a precise one (#4: punch at sigma 25 deg
  // lands 0.25 s sooner than at 15; reach in real time: 99 % at 10 deg, 91 % at 15).
  double punchSigma = 0.4363;          // rad (25 deg), the same for punch commands
  // Keep the optimizer's learned distribution from tick to tick (recentred on the
  // shifted plan), with its step size kept within [0.6, 1] of the command's sigma;
  // false: restart each tick.
  bool keepDistribution = false;
  double eigenGapMultiplier = 10;      // CMA-ES lazy decomposition (see optimizer.h)
  double seedPreviousFraction = 0.07;  // of the first generation, around the shifted previous best (at least 1: exactly it)
  double seedReadyFraction = 0;        // around the ready stance (more seeded copies cost CMA-ES samples: see #4)
  double seedNoise = 0.05;             // rad, spread of the seeded candidates
  int evaluationsPerTick = 60;         // budget (0: no limit, the deadline decides)
  double deadlineSeconds = 0;          // wall-clock budget per tick (0: none)
  double opponentPlanSeconds = 0.15;   // then the opponent is assumed to hold its pose
  // Planning counts a punch as landed at punchMargin x the damage threshold, so that
  // small differences between plan and execution still leave it above the threshold.
  double punchMargin = 1.3;
  // A punch command is a point on a bone of the opponent: planning counts it as landed
  // only on that bone and within this distance of the point.
  double punchRadius = 0.1;            // m
  PlanningModel planning;
  CostWeights costs;
  Eigen::Vector3d guardOffset{0.17, 0.08, -0.05};  // from the head, character frame; y mirrored per hand
  std::vector<std::string> hands{"hand_l", "hand_r"};
  CommitmentOptions commitment;
  uint64_t seed = 1;
};

// Throws AssetError naming the file and field on any problem.
ControllerOptions loadControllerSettings(const std::string& path, const CharacterDef& character);
DamageRule loadDamageRule(const std::string& matchRulesPath);
ControllerOptions defaultControllerSettings(const CharacterDef& character);
// The settings with a fixed number of evaluations per tick (no wall-clock deadline) and
// this seed: headless matches and benches, whose results must not depend on the machine.
ControllerOptions withEvaluationBudget(ControllerOptions s, int evaluations, uint64_t seed);

}  // namespace sparring
