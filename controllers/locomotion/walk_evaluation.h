#pragma once
// Does an imitation policy walk? Deterministic episodes of its mean action from cycle
// frames drawn by seed, each as long as a walker must last (20 s by default), counting
// the falls and the forward speed; optionally under the released random pushes. What
// `sparring-lab self-imitate` reports and the termination ablation compares.
#include <string>
#include <vector>

#include "controllers/learning/policy_file.h"

namespace sparring {

struct WalkEpisode {
  uint64_t seed = 0;
  int startFrame = 0;
  bool fell = false;
  double seconds = 0;        // simulated, until the fall or the end
  double distance = 0;       // forward COM travel (m)
  double rewardPerStep = 0;
  double speed() const { return seconds > 0 ? distance / seconds : 0; }
};

struct WalkEvaluation {
  std::vector<WalkEpisode> episodes;
  int walked() const;            // episodes without a fall
  double meanSpeed() const;      // over the episodes' whole durations (distance / time, averaged)
  double meanRewardPerStep() const;
};

struct WalkEvaluationOptions {
  int episodes = 10;
  double seconds = 20;
  uint64_t seed = 1;           // episode e starts from the frame drawn by seed + e
  std::string pushes = "off";  // "on": the released pushes
};

// The policy must be an imitate policy (its file names character and reference).
WalkEvaluation evaluateWalking(const PolicyFile& policy, const std::string& assets, const WalkEvaluationOptions& settings);

}  // namespace sparring
