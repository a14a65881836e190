#pragma once
// From the cursor to commands: the cursor's ray, where it meets the target plane in
// front of the boxer, and which of the opponent's bones it touches.
#include <Eigen/Core>
#include <glm/glm.hpp>
#include <optional>

#include "engine/scene_def.h"
#include "engine/world_state.h"

namespace sparring::client {

struct Ray {
  Eigen::Vector3d origin, direction;  // direction unit length
};

Ray cursorRay(double px, double py, int width, int height, const glm::mat4& view, const glm::mat4& projection);

// The ray's point on the plane x = depth (in front of red, who faces +x); if the ray
// runs parallel to it, the point at depth along the ray.
Eigen::Vector3d planePoint(const Ray& ray, double depth);

struct Pick {
  int bone = -1;
  double distance = 0;               // along the ray
  Eigen::Vector3d localOffset{0, 0, 0};  // the touched point in the bone's frame
};

// The nearest bone of `character` the ray touches (its capsule, sphere or box, as
// the bounding capsule along its longest axis), in a captured state of the scene:
// the render side never reads the live World.
std::optional<Pick> pickBone(const Ray& ray, const SceneDef& scene, const WorldState& state, int character);

}  // namespace sparring::client
