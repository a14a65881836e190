#pragma once
// Plays a gait cycle (cycle.json) back for the viewer, without GL: time advances by
// the display's frame time x speed; each frame of the cycle is its exact world state,
// and every pass after the first is shifted by the distance one cycle covers, so the
// creature walks on instead of jumping back. Paused, time stands still.
#include <Eigen/Core>

#include "controllers/locomotion/cycle.h"

namespace sparring::client {

class CyclePlayback {
 public:
  explicit CyclePlayback(Cycle cycle);

  void advance(double seconds);  // display time; scaled by speed, ignored while paused
  void seekFrame(double frame);  // in cycle frames from the start (first pass)
  void setPaused(bool p) { paused_ = p; }
  bool paused() const { return paused_; }
  void setSpeed(double s) { speed_ = s; }
  double speed() const { return speed_; }

  // The two states to draw between, and how far between (0: previous, 1: current).
  const WorldState& previous() const { return previous_; }
  const WorldState& current() const { return current_; }
  double alpha() const { return alpha_; }
  int frame() const { return frame_; }          // index of `current` in the cycle
  long pass() const { return pass_; }           // completed passes through the cycle
  const Cycle& cycle() const { return cycle_; }
  Eigen::Vector3d rootPosition(int rootBody) const;  // interpolated, for the follow camera
  const Eigen::Vector3d& stride() const { return stride_; }  // ground covered per pass

 private:
  WorldState shifted(int frame, long pass) const;
  void update();

  Cycle cycle_;
  Eigen::Vector3d stride_{0, 0, 0};
  double time_ = 0, speed_ = 1, alpha_ = 0;
  bool paused_ = false;
  int frame_ = 0;
  long pass_ = 0;
  WorldState previous_, current_;
};

}  // namespace sparring::client
