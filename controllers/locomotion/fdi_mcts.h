#pragma once
// FDI-MCTS as released with the self-imitation locomotion paper (OdeSimpleWalker /
// SCAController): an online
// sampling-based trajectory optimizer. Every control step it grows N trajectories
// depth by depth from the current state over a horizon; at each depth every
// trajectory draws its next control by its slot's role (the shifted previous best,
// the actor exactly, the actor mixed with the prior, free samples around its own last
// control, nearest neighbours of earlier executed states, and the previous step's
// nearby good trajectories), steps its own copy of the world, and is pruned (replaced
// by a fork of a random survivor) when its cost runs too far above the best. The
// first control of the cheapest trajectory is executed.
//
// Sampling is the released code's "KL mode": one Gaussian moment-matched to a
// weighted mixture of the role's components; once a neighbour or actor component is
// present the components' own spreads are dropped. Sampling and pruning run on the
// caller's thread with the planner's RNG; only the world steps run on the pool, one
// world copy per worker: the result is the same at any thread count.
#include <memory>
#include <random>
#include <vector>

#include "controllers/locomotion/gait_actor.h"
#include "controllers/locomotion/gait_task.h"
#include "controllers/rollout_pool.h"
#include "engine/world.h"

namespace sparring {

struct FdiMctsOptions {
  int trajectories = 64;
  int horizon = 36;                 // steps (1.2 s at 30 Hz)
  // Slots per role, in slot order; the rest use the previous-step prior.
  int oldBest = 1, actorExact = 3, actorInformed = 3, free = 16, neighbour = 3;
  double sigmaDeg = 2.5;            // the difference prior around a trajectory's own last control
  double initialSigmaDeg = 25;      // ... before any best trajectory exists (around the rest pose)
  double priorWeight = 1, previousWeight = 5, neighbourWeight = 5, actorWeight = 10;
  double topShare = 0.25;           // previous step's trajectories the previous-step prior looks at
  int neighbours = 3;
  int neighbourMemory = 3600;       // executed (state, control) pairs searched (brute force, L1)
  double pruneMultiplier = 2, pruneMargin = 0.01;
  double brokenCost = 1e6;
  GaitActorOptions actor;
  uint64_t seed = 1;
  // The planning rollouts' solver: the world's own (exact for the gait scenes, as
  // released), or QuickStep with this many iterations (0: the world's), a cheaper model
  // whose plans the exact solver then executes.
  bool quickPlanning = false;
  int planningIterations = 0;
};

// Where one control step's time went (seconds, wall clock; for reports, never for control).
struct FdiMctsTiming {
  double sampling = 0, physics = 0, pruning = 0, actor = 0;
};

class FdiMcts {
 public:
  FdiMcts(const World& world, GaitTask task, FdiMctsOptions settings, int threads);

  // Plans from the world's current state and returns the controls (target angles, one
  // per DOF of the task's character) to execute for the next step. Call record() with
  // the executed control afterwards (done by step()).
  const std::vector<double>& plan(const World& world);
  // plan(), apply it to the world, step it, feed the actor; returns the control.
  const std::vector<double>& step(World& world);
  // After the character was reset (a fall): forget the plans that led there.
  void forgetPlans();

  const GaitTask& task() const { return task_; }
  const FdiMctsOptions& settings() const { return settings_; }
  double bestCost() const { return bestCost_; }
  int broken() const { return broken_; }  // broken steps seen while planning, so far
  const FdiMctsTiming& timing() const { return timing_; }
  const GaitActor& actor() const { return actor_; }
  long steps() const { return steps_; }

 private:
  enum class Role { OldBest, ActorExact, ActorInformed, Free, Neighbour, Previous };
  struct Trajectory {
    WorldState state;
    std::vector<double> stateVector;
    std::vector<double> lastControl;
    std::vector<double> controls;  // depth x dof
    double cost = 0, lastStepCost = 0;
  };
  struct Component {
    const double* mean;
    double weight, sigma;  // sigma in radians
    bool informed;         // a neighbour or actor: drops every sigma
  };
  Role roleOf(int slot) const;
  void sample(Trajectory& t, int slot, int depth, double* out);
  void mixture(const std::vector<Component>& parts, double* out);
  void nearestNeighbours(const std::vector<double>& state, std::vector<int>& out) const;
  const double* nearestPrevious(const std::vector<double>& state, int depth) const;

  GaitTask task_;
  FdiMctsOptions settings_;
  RolloutPool pool_;
  std::vector<std::unique_ptr<World>> workers_;
  int dofs_;
  std::vector<double> lo_, hi_, rest_;
  std::mt19937_64 rng_;
  GaitActor actor_;

  std::vector<Trajectory> trajectories_;
  std::vector<double> bestControls_;  // previous step's best sequence (depth x dof); empty before one exists
  double prevEndStateCost_ = 0;
  // The previous step's best few trajectories: their states and controls per depth.
  std::vector<std::vector<double>> previousStates_, previousControls_;  // [trajectory][depth x size]
  std::vector<std::vector<double>> memoryStates_, memoryControls_;      // executed pairs (ring)
  size_t memoryNext_ = 0;
  std::vector<double> control_, executedState_;
  double bestCost_ = 0;
  int broken_ = 0;
  long steps_ = 0;
  FdiMctsTiming timing_;
};

}  // namespace sparring
