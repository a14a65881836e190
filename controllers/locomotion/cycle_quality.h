#pragma once
// How good a reference a cycle is, before any policy learns it: how well its last frame
// joins its first (the jump a policy must make at every wrap), its speed, and the
// oracle: the cycle's own controls replayed open loop from its frames in the imitation
// env (residual actions of zero), the best reward a policy can hope for and how long
// the reference alone stays up.
#include <vector>

#include "controllers/locomotion/cycle.h"
#include "controllers/locomotion/imitation_env.h"

namespace sparring {

struct CycleClosure {
  // Root-mean-square over bones of the heading-normalized orientation change (rad), and
  // over end effectors of the root-relative position change (m).
  double medianStepAngle = 0, closingAngle = 0;
  double medianStepEffector = 0, closingEffector = 0;
  // The closing jump over the median frame-to-frame change: 1 joins as smoothly as
  // any other step; several times that is a visible jump.
  double angleRatio() const { return medianStepAngle > 0 ? closingAngle / medianStepAngle : 0; }
  double effectorRatio() const { return medianStepEffector > 0 ? closingEffector / medianStepEffector : 0; }
};
CycleClosure cycleClosure(const Cycle& cycle);

struct OracleRun {
  int startFrame = 0;
  int steps = 0;               // until the fall or the time limit
  bool fell = false;
  double rewardPerStep = 0;    // over the whole run
  double firstCycleRewardPerStep = 0;  // over the first len(cycle) steps (or fewer before a fall)
  double secondsUp() const;    // steps at the env's rate
  double stepSeconds = 0;
};
// One open-loop replay of the reference's controls from startFrame for at most maxSteps
// steps. settings: the env's (its actions are made residual here; no termination by
// reward, no pushes).
OracleRun replayReference(const SceneDef& scene, const Cycle& cycle, int startFrame, int maxSteps, ImitationOptions settings = {});

}  // namespace sparring
