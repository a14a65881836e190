#pragma once
// Smooths what the player sees of the network's corrections. Each planned tick the
// client predicts the world afresh from the newest snapshot, so when that snapshot
// disagrees with the previous prediction (the opponent did not do what its plan said)
// the opponent would jump. Here every body is drawn at the new prediction plus an
// offset: the gap between where the last drawn body was heading (position and
// orientation carried on by its velocities) and the new prediction, shrunk by
// exp(-dt / tau) per tick. The simulation is untouched: only the drawn copy moves.
#include <vector>

#include <Eigen/Geometry>

#include "engine/world_state.h"

namespace sparring {

inline constexpr double kDefaultSmoothingSeconds = 0.1;  // the client's time constant unless told otherwise

class CorrectionSmoother {
 public:
  explicit CorrectionSmoother(double tauSeconds = 0.1, double snapMeters = 0.5) : tau_(tauSeconds), snap_(snapMeters) {}

  // The state to draw for `predicted`, `dt` simulated seconds after the previous call.
  // A body whose gap exceeds snapMeters (a new round, a reset) is drawn where predicted.
  WorldState smooth(const WorldState& predicted, double dt);
  void reset() { shown_.bodies.clear(); }
  // Largest drawn offset of any body in the last call: what the smoothing hides now (m).
  double offsetMeters() const { return offset_; }

 private:
  double tau_, snap_;
  WorldState shown_;
  double offset_ = 0;
};

}  // namespace sparring
