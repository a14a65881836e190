#pragma once
// Imitating a gait's cycle (Publication II, part 2): an Env in which a policy learns to
// walk like the cycle FDI-MCTS found (cycle.json), with Reference State Initialization
// and the Termination Curriculum.
//
// Observation, "released": the planner's state vector (GaitTask::state, section A1) with
// the cycle phase (reference frame / frames) in its spare slot. "heading": as DeepMimic
// reads it, everything in the root's heading frame: root height, root rotation without
// its heading, root linear velocity, bone angular velocities, DOF angles, the walking
// direction (cos, sin) and the phase (cos, sin), so that a turned character sees the
// same state and the phase has no jump at the wrap.
// Action, "absolute": one value in [-1, 1] per DOF, the target angle lo + (a + 1) / 2
// (hi - lo) as released (clipped here; the released code passed unclipped samples to the
// motors). "residual": the reference's own target for the step (the control FDI-MCTS
// executed into the next frame) plus a x residualScale x (hi - lo) / 2, so that the zero
// action replays the reference and the policy learns the feedback around it.
// Reset (RSI): the exact world state of a uniformly random cycle frame.
// Step: the reference advances one frame, then the world steps once; at the cycle's
// end it wraps to frame 0 re-anchored to the character (its COM target moves on from
// where the character is, by the cycle's stride).
// Reward: 0.3 task + 0.7 imitation (section A4), each in [0, 1]:
//   task      = exp(-2.5 |v* - v_COM,xy|^2), v* = 1 m/s forward
//   imitation = .65 exp(-26 pose / bones) + .1 exp(-1.3 vel / bones)
//             + .15 exp(-160 effectors / effectors) + .1 exp(-10 com)
// with pose the sum of squared angles between heading-normalized world bone
// orientations, vel the same for angular velocities, effectors the squared distances
// of root-relative end effectors (both sides in the same frame, unlike the released
// code), com the squared distance to the anchored reference COM.
// Ends: a fall bone touching the ground, or a blown-up state, terminates with reward
// 0; so does a step reward below the termination threshold (TC); max_steps truncates.
#include <limits>
#include <memory>
#include <random>
#include <string>

#include "controllers/learning/env.h"
#include "controllers/locomotion/cycle.h"
#include "controllers/locomotion/gait_task.h"
#include "engine/scene_def.h"
#include "engine/world.h"

namespace sparring {

// When a low step reward ends an episode: never, below a constant, or below a
// threshold that falls linearly over training (the Termination Curriculum).
struct TerminationRule {
  enum class Kind { None, Constant, Curriculum } kind = Kind::Curriculum;
  double from = 0.75, to = 0.5;  // Constant uses `from`
  long iterations = 5000;        // Curriculum: from -> to over this many training iterations
  double threshold(long iteration) const;  // -infinity for None
  std::string name() const;                // "curriculum", "none", "constant:0.75"
};
// "curriculum", "none" or "constant:X" (0 < X <= 1); throws std::invalid_argument.
TerminationRule parseTermination(const std::string& text);

// Random pushes (released, disabled there): every U(interval) steps a force of
// U(force) N along each horizontal axis (a fifth of it upward) on a random bone, for one step.
struct PushOptions {
  bool enabled = false;
  double minForce = 200, maxForce = 500;  // N
  int minInterval = 60, maxInterval = 150;  // steps
  // For this many steps after a push a low step reward does not end the episode (a fall
  // still does): the push put the character off its reference, and what training must
  // see is whether it recovers, not that the push worked.
  int graceSteps = 0;
};
// "off", "on" (the released ranges) or "FMIN:FMAX:IMIN:IMAX" (N, N, steps, steps);
// throws std::invalid_argument naming the problem.
PushOptions parsePushes(const std::string& text);

enum class ImitationObservation { Released, Heading };
enum class ImitationActions { Absolute, Residual };
// "released" | "heading", "absolute" | "residual"; throw std::invalid_argument.
ImitationObservation parseImitationObservation(const std::string& text);
ImitationActions parseImitationActions(const std::string& text);

// Evaluation episodes of the imitation env: 20 s, the length a walker must last.
constexpr double kImitationEvaluationSeconds = 20;

struct ImitationOptions {
  TerminationRule termination;
  int maxSteps = 100;  // a training episode (section A4); evaluations pass their own
  double maxSeconds = 0;  // > 0: the time limit in seconds instead (whole steps)
  // The time limit anneals from maxStepsStart (> 0) to maxSteps over maxStepsIterations
  // training iterations (DeepMimic: 0.5 s to 20 s).
  int maxStepsStart = 0;
  long maxStepsIterations = 0;
  ImitationObservation observation = ImitationObservation::Released;
  ImitationActions actions = ImitationActions::Absolute;
  double residualScale = 0.5;  // residual actions: a = 1 moves the target this share of the half range
  bool referenceSpeed = false;  // the task term asks for the cycle's own speed instead of goal.speed
  double taskWeight = 0.3, imitationWeight = 0.7;
  PushOptions pushes;
  GaitGoal goal;       // the task reward's speed and direction
};

// The imitation reward's terms for a frame against its reference.
struct ImitationTerms {
  double pose = 0, velocity = 0, effectors = 0, com = 0;  // sums of squares (rad^2, (rad/s)^2, m^2, m^2)
  int bones = 1, effectorCount = 1;
  double reward() const;  // in [0, 1]: 1 exactly on the reference
};
// referenceCom: the reference frame's COM placed in the world (anchored).
ImitationTerms imitationTerms(const CycleFrame& now, const CycleFrame& reference, const Eigen::Vector3d& referenceCom);

class ImitationEnv : public Env {
 public:
  // Throws std::invalid_argument when the cycle does not belong to the scene's one
  // character (cyclePath names the file) or has too few frames.
  ImitationEnv(const SceneDef& scene, Cycle cycle, const std::string& cyclePath, ImitationOptions settings = {});

  const EnvSpec& spec() const override { return spec_; }
  void reset(uint64_t seed, Eigen::Ref<Eigen::VectorXd> observation) override;
  StepResult step(const Eigen::Ref<const Eigen::VectorXd>& action, Eigen::Ref<Eigen::VectorXd> observation) override;
  void setTrainingIteration(long iteration) override;
  std::vector<std::string> stateNames() const override;
  std::vector<double> state() const override;
  const World* world() const override { return world_.get(); }
  bool push(const Eigen::Vector3d& force) override;  // on the root bone, during the next step

  // Start the next episodes at this cycle frame instead of a random one (-1: random).
  void setStartFrame(int frame);
  int referenceFrame() const { return frame_; }
  double terminationThreshold() const { return threshold_; }
  const ImitationTerms& lastTerms() const { return terms_; }
  double lastTaskReward() const { return taskReward_; }
  bool fallen() const { return fallen_; }
  const Cycle& cycle() const { return cycle_; }
  double referenceSpeed() const;  // the cycle's mean speed over the ground (m/s)
  double taskSpeed() const { return taskSpeed_; }  // what the task term asks
  double forwardPosition() const { return task_->forwardPosition(*world_); }  // the COM along the walking direction (m)
  Eigen::Vector3d referenceCom() const;  // the current reference frame's COM, anchored

 private:
  void observe(Eigen::Ref<Eigen::VectorXd> o) const;
  void advanceReference();
  void randomPush();

  ImitationOptions settings_;
  Cycle cycle_;
  EnvSpec spec_;
  std::unique_ptr<World> world_;
  std::unique_ptr<GaitTask> task_;
  std::unique_ptr<CycleRecorder> framer_;  // turns world states into cycle frames
  std::vector<double> lo_, hi_, targets_;
  Eigen::Vector2d anchor_{0, 0}, stride_{0, 0};
  std::mt19937_64 rng_;
  int frame_ = 0, startFrame_ = -1, steps_ = 0, nextPush_ = 0, lastPush_ = -1000000;
  Eigen::Vector3d queuedPush_{0, 0, 0};
  double threshold_ = -std::numeric_limits<double>::infinity();
  double taskSpeed_ = 1;
  ImitationTerms terms_;
  double taskReward_ = 0;
  bool fallen_ = false;
};

// An imitation env from the lab's env options (character, reference, termination,
// pushes...): what makeEnv("imitate") and the walking test build. Throws
// std::invalid_argument naming the option at fault.
std::unique_ptr<ImitationEnv> makeImitationEnv(const std::string& assetsDir, const EnvOptions& options);

}  // namespace sparring
