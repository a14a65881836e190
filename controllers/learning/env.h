#pragma once
// The reinforcement-learning environment interface (Gymnasium's, in C++): reset with
// a seed, step with an action, observe, reward, terminated (a real end: a fall) or
// truncated (the time limit). Actions outside the bounds are clipped by the env.
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "engine/world_state.h"

namespace sparring {

class World;

struct EnvSpec {
  std::string name;
  int observations = 0, actions = 0;
  Eigen::VectorXd low, high;  // action bounds
  int maxSteps = 1000;        // the time limit: truncated after this many steps
  double stepSeconds = 0;     // simulated seconds per step (0: the env has no physical time)
};

// An episode's whole state at one moment, for planners that branch rollouts from it
// (the online HLC): restoring it continues bit-identically. A push queued by a viewer
// is not part of it.
struct EnvSnapshot {
  WorldState world;
  long steps = 0;  // into the episode (the time limit counts on from here)
};

struct StepResult {
  double reward = 0;
  bool terminated = false, truncated = false;
  // Terminated by a low step reward (the imitation env's termination threshold), not by a fall.
  bool lowReward = false;
  bool done() const { return terminated || truncated; }
};

class Env {
 public:
  virtual ~Env() = default;
  virtual const EnvSpec& spec() const = 0;
  virtual void reset(uint64_t seed, Eigen::Ref<Eigen::VectorXd> observation) = 0;
  virtual StepResult step(const Eigen::Ref<const Eigen::VectorXd>& action, Eigen::Ref<Eigen::VectorXd> observation) = 0;
  // The physical state as named columns, for rollout CSVs and viewers.
  virtual std::vector<std::string> stateNames() const = 0;
  virtual std::vector<double> state() const = 0;
  // Curricula follow training: the trainer tells its envs each iteration's number
  // before collecting (the imitation env's Termination Curriculum reads it).
  virtual void setTrainingIteration(long /*iteration*/) {}
  // Viewers: the world the env simulates (nullptr: it has none), and a shove of the
  // character's root by this force (N, world frame) during the next physics step;
  // false where the env cannot be pushed.
  virtual const World* world() const { return nullptr; }
  virtual bool push(const Eigen::Vector3d& /*force*/) { return false; }
  // Planners: capture the episode's state (false where the env cannot), and continue
  // from a snapshot of an env built the same way (throws std::invalid_argument otherwise).
  virtual bool snapshot(EnvSnapshot& /*out*/) const { return false; }
  virtual void restore(const EnvSnapshot& /*snapshot*/);
};

// What an env needs beyond its name.
struct EnvOptions {
  std::string task;                       // pendulum: "" (Gymnasium's reward) or "thesis" (cost sum of angle^2 + torque^2)
  // ODE envs: "target" (target angles) or "torque" (joint torques, for analysis);
  // imitate: "target" (absolute target angles, as released) or "residual" (corrections
  // to the reference's own targets, residualScale of the half range at 1).
  std::string actions = "target";
  double residualScale = 0.5;
  std::string character;                  // imitate: the character (its gait scene, ASSETS/scenes/NAME.json)
  std::string reference;                  // imitate: the cycle file (sparring-lab gait writes DIR/cycle.json)
  std::string termination = "curriculum";  // imitate: curriculum, none or constant:X
  long terminationIterations = 5000;      // imitate: the curriculum's length in training iterations
  bool evaluation = false;                // evaluation episodes: no curriculum or early termination by reward
  int startFrame = -1;                    // imitate: every episode at this cycle frame (-1: random)
  int maxSteps = 0;                       // the time limit in steps (0: the env's own)
  // imitate: the training time limit grows from maxStepsStart steps (0: no anneal) to
  // the limit over maxStepsIterations training iterations.
  int maxStepsStart = 0;
  long maxStepsIterations = 0;
  std::string observation = "released";   // imitate: released (section A1 and the phase) or heading (DeepMimic's frame)
  std::string taskSpeed;                  // imitate: the task term's speed in m/s ("": 1, as released; "reference": the cycle's)
  std::string pushes = "off";             // imitate: random pushes, off, on or FMIN:FMAX:IMIN:IMAX (N, steps)
  int pushGrace = 0;                      // imitate: steps after a push in which a low reward ends no episode
  // ODE locomotion envs: each action held for this many of the env's own steps (its
  // frame_skip physics steps each), the episode's time limit kept in seconds; 0 or 1:
  // every step. The LLC paper controls at about 10 Hz: exploreActionRepeat().
  int actionRepeat = 0;
  // ODE locomotion envs: act through this LLC file (sparring-lab llc writes DIR/llc.json):
  // the action becomes its H target states (controllers/llc/llc_env.h); the action
  // repeat defaults to the LLC's.
  std::string llc;
};

// The LLC paper's control rate for an env stepping every stepSeconds: int(1 / dt / 10)
// env steps per action, about 10 Hz (12 for our 0.008 s locomotion steps); 1 for an env
// without physical time.
int exploreActionRepeat(double stepSeconds);

// Seeds for derived streams (env i's episode e, an iteration's sampling...):
// splitmix64 of the combination, so nearby inputs give unrelated seeds.
uint64_t mixSeed(uint64_t a, uint64_t b, uint64_t c = 0);

}  // namespace sparring
