#pragma once
// Middle-level control of a boxer: a model-predictive controller that, every tick
// (30 Hz of simulated time), optimizes a target-angle spline over the horizon by
// simulating candidate futures of the whole scene, and returns the first tick's
// targets of the best one.
//
// Per tick: the previous best plan is shifted by one tick; the optimizer (CMA-ES by
// default) restarts around it with part of the first generation seeded around that
// shifted plan and part around the ready stance; every candidate is rolled out from
// the current state on a per-worker copy of the scene (the opponent follows its last
// known plan for opponentPlanSeconds, then holds its pose); the budget is a number of
// evaluations and/or a wall-clock deadline (anytime: the best so far is used).
#include <algorithm>
#include <chrono>
#include <memory>
#include <random>
#include <span>
#include <vector>

#include "controllers/arm_reach.h"
#include "controllers/boxer_command.h"
#include "controllers/boxer_settings.h"
#include "controllers/hits.h"
#include "controllers/optimizer.h"
#include "controllers/rollout_pool.h"
#include "controllers/target_spline.h"
#include "engine/world.h"

namespace sparring {

struct CostTerms {
  double pose = 0, move = 0, guard = 0, punch = 0, effort = 0;
  double commit = 0;  // CommitmentMode::Deviation: the change against the continued plan
  double task() const { return pose + move + guard + punch + effort; }  // what the command asks
  double total() const { return task() + commit; }
};

struct RolloutResult {
  CostTerms terms;
  bool hit = false;           // a damaging hit by the commanded hand (Punch)
  double bestMomentum = 0;    // strongest hand-on-target contact
  double cost() const { return terms.total(); }
};

// What a controller knows of its opponent: a plan made `ageTicks` ticks ago.
struct OpponentModel {
  TargetPlan plan;            // empty: hold the targets of the current state
  int ageTicks = 0;
};

struct TickStats {
  int evaluations = 0, generations = 0;
  double bestCost = 0;
  CostTerms bestTerms;
  bool predictsHit = false;
  double wallSeconds = 0;     // time spent in tick()
  bool deadlineReached = false;
  bool committed = false;     // the commitment held this tick (on, a plan to continue, no release)
  bool keptPlan = false;      // CommitmentMode::Margin: no candidate was worth the switch
};

// Whether a new command asks the boxer for something else than its plan was made for, so
// that a commitment to the plan must give way at once: another type, hand or target bone,
// or a target moved further than `releaseMeters` since the last tick.
bool commandReleasesCommitment(const BoxerCommand& before, const BoxerCommand& now, double releaseMeters);

class BoxerController {
 public:
  BoxerController(const SceneDef& scene, int self, ControllerOptions settings, int threads = 1);

  int self() const { return self_; }
  int opponent() const { return opponent_; }
  double tickSeconds() const { return 1.0 / settings_.tickHz; }
  int ticksPerHorizon() const { return ticks_; }

  void setCommand(const BoxerCommand& c) { command_ = c; }
  const BoxerCommand& command() const { return command_; }

  // Plans from `now` and returns the targets for the coming tick.
  std::span<const double> tick(const WorldState& now, const OpponentModel& opponent);

  const TargetPlan& plan() const { return plan_; }
  const TickStats& stats() const { return stats_; }
  const ControllerOptions& settings() const { return settings_; }
  void setSettings(const ControllerOptions& s);  // live tuning; rebuilds the optimizer
  // The per-tick budget only (keeps the optimizer's state): the game sets the deadline
  // from the wall time a tick gets.
  void setBudget(int evaluationsPerTick, double deadlineSeconds) {
    settings_.evaluationsPerTick = evaluationsPerTick;
    settings_.deadlineSeconds = deadlineSeconds;
  }
  // How many ticks ahead the plan commitment covers (a networked player follows its link).
  void setCommitmentTicks(int ticks) { settings_.commitment.ticks = std::clamp(ticks, 1, 60); }
  void forgetPlan() { plan_ = TargetPlan{}; }

  // One rollout (used by tick(), tests and analysis tools). Also returns, when
  // wanted, the commanded hand's positions at each tick (the predicted path).
  RolloutResult evaluate(const WorldState& now, const OpponentModel& opponent, const TargetPlan& candidate,
                         int worker = 0, std::vector<Eigen::Vector3d>* handPath = nullptr);

  std::span<const double> lowerLimits() const { return lo_; }
  std::span<const double> upperLimits() const { return hi_; }

 private:
  RolloutResult rollout(World& w, const WorldState& now, const OpponentModel& opponent, const TargetPlan& plan,
                        const Eigen::Ref<const Eigen::VectorXd>& knots, std::vector<Eigen::Vector3d>* handPath);
  Eigen::Vector3d commandTarget(const World& w, int hand) const;
  void buildOptimizer();
  void seedFirstGeneration(const TargetPlan& shifted);
  // This tick's commitment to the continued plan (committedTargets_, frozenKnots_), or none.
  void commitTo(const TargetPlan& shifted, bool committed);
  // Freeze: every candidate of the generation `pop` from firstColumn on keeps the continued plan's frozen knots.
  void freezeCandidates(const Eigen::MatrixXd& pop, const Eigen::VectorXd& shiftedKnots, int firstColumn);
  // shapeSearch: every sampled candidate's step from the mean, scaled per knot by knotScale_.
  void shapeCandidates(const Eigen::MatrixXd& pop, int firstColumn);

  SceneDef planningScene_;
  int self_, opponent_;
  ControllerOptions settings_;
  int dofs_, ticks_, stepsPerTick_, knotTicks_, opponentPlanTicks_;
  std::vector<double> lo_, hi_, ready_;
  std::vector<double> oppLo_, oppHi_;  // the opponent's joint limits, for its plan
  int hand_[2], head_;
  BoxerCommand command_;
  std::vector<std::unique_ptr<World>> workers_;
  std::unique_ptr<RolloutPool> pool_;
  std::unique_ptr<Optimizer> optimizer_;
  std::unique_ptr<HitClassifier> hits_;
  Eigen::VectorXd fitness_;
  std::vector<RolloutResult> results_;
  TargetPlan plan_;
  Eigen::VectorXd bestKnots_;  // best evaluated candidate of this tick
  BoxerCommand lastCommand_;   // the command of the last tick, against which a release is judged
  int sinceRelease_ = 0;       // ticks since the commitment was last released
  // Within a committed tick: the continued plan's targets of ticks 1..K (Deviation, K x
  // dofs) and the number of knots held at the continued plan's (Freeze). Empty and 0
  // otherwise, so that evaluate() outside a tick has no commitment term.
  std::vector<double> committedTargets_;
  int frozenKnots_ = 0;
  std::vector<double> knotScale_;  // shapeSearch: per knot, the share of its influence past the committed ticks
  std::unique_ptr<ArmReach> reach_[2];
  // reachSeed: the continued plan with the arm(s) the command moves sent to their targets at
  // once (a punch's: `through` m past its point). False when there is nothing to reach for.
  bool reachSeedFor(const WorldState& now, const TargetPlan& shifted, double through, Eigen::VectorXd& knots);
  std::vector<double> action_;
  TickStats stats_;
  std::mt19937_64 rng_;
  boost::random::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace sparring
