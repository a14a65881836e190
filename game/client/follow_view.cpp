#include "game/client/follow_view.h"

#include <GLFW/glfw3.h>

#include <algorithm>
#include <cmath>
#include <glm/gtc/matrix_transform.hpp>

#include "game/client/cycle_playback.h"
#include "game/client/policy_playback.h"
#include "game/client/replay_playback.h"

namespace sparring::client {

void FollowCamera::handleKeys(GLFWwindow* window) {
  if (glfwGetKey(window, GLFW_KEY_LEFT) == GLFW_PRESS) yaw += 0.02;
  if (glfwGetKey(window, GLFW_KEY_RIGHT) == GLFW_PRESS) yaw -= 0.02;
  if (glfwGetKey(window, GLFW_KEY_EQUAL) == GLFW_PRESS) distance = std::max(1.5, distance - 0.03);
  if (glfwGetKey(window, GLFW_KEY_MINUS) == GLFW_PRESS) distance = std::min(12.0, distance + 0.03);
}

void FollowCamera::begin(Renderer& renderer, const Eigen::Vector3d& root, int width, int height) const {
  // At the root's height (a little lower for tall ones), from the side, behind and above.
  const glm::vec3 focus(float(root.x()), float(root.y()), float(std::max(0.5, root.z() * 0.8)));
  const glm::vec3 eye = focus + glm::vec3(std::cos(yaw) * distance, std::sin(yaw) * distance, 0.35f * distance);
  const glm::mat4 view = glm::lookAt(eye, focus, glm::vec3(0, 0, 1));
  const glm::mat4 proj = glm::perspective(glm::radians(50.0f), float(width) / std::max(1, height), 0.05f, 100.0f);
  renderer.beginFrame(width, height, view, proj);
  renderer.setGroundCentre(root.x(), root.y());
}

double FrameClock::next() {
  const auto now = std::chrono::steady_clock::now();
  const double wall = std::chrono::duration<double>(now - last_).count();
  last_ = now;
  return fixed_ > 0 ? fixed_ : std::min(wall, 0.1);
}

bool KeyEdges::pressed(GLFWwindow* window, int key) {
  const bool down = glfwGetKey(window, key) == GLFW_PRESS;
  const bool edge = down && !was_[key];
  was_[key] = down;
  return edge;
}

template <class Playback>
void handlePlaybackKeys(GLFWwindow* window, KeyEdges& keys, Playback& playback) {
  if (keys.pressed(window, GLFW_KEY_P) || keys.pressed(window, GLFW_KEY_SPACE)) playback.setPaused(!playback.paused());
  for (int i = 0; i < 5; ++i)
    if (keys.pressed(window, GLFW_KEY_1 + i)) playback.setSpeed(kViewSpeeds[i]);
}
template void handlePlaybackKeys<CyclePlayback>(GLFWwindow*, KeyEdges&, CyclePlayback&);
template void handlePlaybackKeys<PolicyPlayback>(GLFWwindow*, KeyEdges&, PolicyPlayback&);
template void handlePlaybackKeys<ReplayPlayback>(GLFWwindow*, KeyEdges&, ReplayPlayback&);

}  // namespace sparring::client
