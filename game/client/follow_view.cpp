#include "game/client/follow_view.h"

#include <algorithm>
#include <cmath>
#include <glm/gtc/matrix_transform.hpp>

namespace sparring::client {

void FollowCamera::steer(const HeldKeys& held) {
  if (held.orbitLeft) yaw += 0.02;
  if (held.orbitRight) yaw -= 0.02;
  if (held.zoomIn) distance = std::max(1.5, distance - 0.03);
  if (held.zoomOut) distance = std::min(12.0, distance + 0.03);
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

}  // namespace sparring::client
