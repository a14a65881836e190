#pragma once
// Plays a trained policy (a policy.json of sparring-lab train) back for the viewer,
// without GL: the env it was trained on, rebuilt from the file as rollouts rebuild it,
// in an evaluation episode without a time limit, acting with the policy's mean. Or
// replays a high-level controller's episode (a result.json of sparring-lab hlc): the
// env and task it was solved in, from its start, with its recorded actions (raw or
// the LLC's targets), bit-identical to the run; at its end it starts over.
// Display time x speed advances the env by whole steps; paused, time stands still.
// A push shoves the character's root during the next step; after a fall the character
// lies for a second, then a new episode starts. The speed trace keeps the last ten
// seconds of forward speed for the HUD.
#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "controllers/learning/env.h"
#include "controllers/learning/policy_file.h"
#include "engine/world.h"

namespace sparring::client {

// Whether the file is a policy file or an hlc result (its "format"), so `--view` knows
// what to play.
bool isPolicyFile(const std::string& path);

class PolicyPlayback {
 public:
  // Throws AssetError or std::invalid_argument naming the file when it cannot be
  // played: unreadable, another env's shapes, or an env without a world (pendulum).
  PolicyPlayback(const std::string& policyPath, const std::string& assets, uint64_t seed = 1);

  void advance(double seconds);  // display time; scaled by speed, ignored while paused
  void setPaused(bool p) { paused_ = p; }
  bool paused() const { return paused_; }
  void setSpeed(double s) { speed_ = s; }
  double speed() const { return speed_; }
  // Change the whole character's velocity by about this much (m/s, world frame), as a
  // force on its root for one physics step.
  void push(const Eigen::Vector3d& deltaVelocity);
  void restart();  // a new episode, with the next seed

  const WorldState& previous() const { return previous_; }
  const WorldState& current() const { return current_; }
  double alpha() const { return alpha_; }
  const SceneDef& scene() const { return env_->world()->def(); }
  Eigen::Vector3d rootPosition() const;  // interpolated, for the follow camera

  const std::string& envName() const { return envName_; }
  const std::string& label() const { return label_; }  // "policy", or the result's method, task and action space
  double episodeReturn() const { return return_; }
  bool replay() const { return !recorded_.empty(); }
  double recordedReturn() const { return recordedReturn_; }  // what the result file says its episode returned
  double episodeSeconds() const { return steps_ * stepSeconds_; }
  double forwardSpeed() const { return speed_mps_; }  // m/s over the last step
  double meanSpeed() const { return steps_ ? distance_ / episodeSeconds() : 0; }
  bool fallen() const { return fallenFor_ >= 0; }  // lying (or, replaying, at the recorded episode's end)
  bool ended() const { return ended_; }            // a replay at the recorded episode's end
  int falls() const { return falls_; }
  int pushes() const { return pushes_; }
  long episode() const { return episode_; }
  const std::vector<float>& speedTrace() const { return trace_; }  // oldest first

 private:
  void step();
  double comX() const;
  void loadResult(const std::string& path, EnvOptions& options);

  std::string envName_, label_ = "policy";
  PolicyFile policy_;
  std::vector<Eigen::VectorXd> recorded_;  // a result's actions (empty: the policy acts)
  uint64_t startSeed_ = 1;
  double return_ = 0, recordedReturn_ = 0;
  bool ended_ = false;
  std::unique_ptr<Env> env_;
  Eigen::VectorXd obs_, x_, mean_, logStd_;
  uint64_t seed_;
  long episode_ = 0;
  double stepSeconds_ = 0, mass_ = 0;
  double time_ = 0, speed_ = 1, alpha_ = 0;
  bool paused_ = false;
  long steps_ = 0;
  double distance_ = 0, speed_mps_ = 0, fallenFor_ = -1;
  int falls_ = 0, pushes_ = 0;
  size_t traceLength_ = 0;
  std::vector<float> trace_;
  WorldState previous_, current_;
};

}  // namespace sparring::client
