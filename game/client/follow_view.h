#pragma once
// What both viewers (`--view cycle.json`, `--view policy.json`) share: a camera that
// follows the character's root from the side, orbiting with the arrow keys and zooming
// with +/-; key presses as edges; the playback speeds of keys 1-5.
#include <Eigen/Core>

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

}  // namespace sparring::client
