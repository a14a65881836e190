#pragma once
// What the viewers (a replay, a gait cycle, a policy) share: a camera that follows the
// character's root from the side, orbiting with the arrow keys and zooming with +/-; the
// playback speeds of keys 1-5; the frame clock.
#include <Eigen/Core>
#include <chrono>

#include "game/client/key_map.h"
#include "game/client/renderer.h"

namespace sparring::client {

inline constexpr double kViewSpeeds[5] = {0.12, 0.25, 0.5, 1.0, 2.0};

struct FollowCamera {
  double yaw = -1.1, distance = 4.0;
  void steer(const HeldKeys& held);  // held arrows orbit, held +/- zoom
  // Begin a frame of the renderer looking at the root, its ground centred under it.
  void begin(Renderer& renderer, const Eigen::Vector3d& root, int width, int height) const;
};

// Display seconds to advance each frame: the fixed frame time of scripted runs (> 0),
// else the wall time since the previous frame, at most 0.1 s.
class FrameClock {
 public:
  explicit FrameClock(double fixedSeconds) : fixed_(fixedSeconds) {}
  double next();

 private:
  double fixed_;
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

}  // namespace sparring::client
