#pragma once
// What both viewers (`--view cycle.json`, `--view policy.json`) share: a camera that
// follows the character's root from the side, orbiting with the arrow keys and zooming
// with +/-; key presses as edges; the playback speeds of keys 1-5.
#include <Eigen/Core>
#include <chrono>

#include "game/client/gl.h"
#include "game/client/renderer.h"

struct GLFWwindow;

namespace sparring::client {

inline constexpr double kViewSpeeds[5] = {0.12, 0.25, 0.5, 1.0, 2.0};

struct FollowCamera {
  double yaw = -1.1, distance = 4.0;
  void handleKeys(GLFWwindow* window);  // held arrows orbit, held +/- zoom
  // Begin a frame of the renderer looking at the root, its ground centred under it.
  void begin(Renderer& renderer, const Eigen::Vector3d& root, int width, int height) const;
};

// A key counts once per press, not once per frame it is held.
class KeyEdges {
 public:
  bool pressed(GLFWwindow* window, int key);

 private:
  bool was_[512] = {};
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

// The playback keys both viewers share: P or space pause, 1-5 the speeds above.
// Playback: anything with paused(), setPaused(bool) and setSpeed(double).
template <class Playback>
void handlePlaybackKeys(GLFWwindow* window, KeyEdges& keys, Playback& playback);

}  // namespace sparring::client
