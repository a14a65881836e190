#include "game/client/picking.h"

#include <algorithm>
#include <cmath>

namespace sparring::client {

Ray cursorRay(double px, double py, int width, int height, const glm::mat4& view, const glm::mat4& projection) {
  const glm::mat4 inverse = glm::inverse(projection * view);
  const float x = float(2 * px / std::max(1, width) - 1), y = float(1 - 2 * py / std::max(1, height));
  glm::vec4 nearPoint = inverse * glm::vec4(x, y, -1, 1), farPoint = inverse * glm::vec4(x, y, 1, 1);
  nearPoint /= nearPoint.w;
  farPoint /= farPoint.w;
  Ray r;
  r.origin = {nearPoint.x, nearPoint.y, nearPoint.z};
  r.direction = Eigen::Vector3d(farPoint.x - nearPoint.x, farPoint.y - nearPoint.y, farPoint.z - nearPoint.z).normalized();
  return r;
}

Eigen::Vector3d planePoint(const Ray& ray, double depth) {
  if (std::abs(ray.direction.x()) < 1e-6) return ray.origin + depth * ray.direction;
  const double t = (depth - ray.origin.x()) / ray.direction.x();
  return ray.origin + std::max(0.0, t) * ray.direction;
}

namespace {
template <typename PoseOf>
std::optional<Pick> pickBones(const Ray& ray, const CharacterDef& cd, PoseOf poseOf) {
  std::optional<Pick> best;
  for (int b = 0; b < static_cast<int>(cd.bones.size()); ++b) {
    const ShapeDef& s = cd.bones[b].shape;
    Eigen::Vector3d c;
    Eigen::Matrix3d R;
    poseOf(b, c, R);
    double radius = s.radius, half = 0;
    Eigen::Vector3d axis = R.col(2);
    if (s.type == ShapeType::Capsule) half = s.length / 2;
    if (s.type == ShapeType::Box) {
      int longest = 0;
      s.size.maxCoeff(&longest);
      axis = R.col(longest);
      half = s.size[longest] / 2;
      Eigen::Vector3d rest = s.size;
      rest[longest] = 0;
      radius = rest.maxCoeff() / 2;
    }
    // Closest approach of the ray to the bone's segment [c - half axis, c + half axis].
    const Eigen::Vector3d w = ray.origin - c;
    const double a = axis.dot(ray.direction), d = ray.direction.dot(w), e = axis.dot(w);
    const double denom = 1 - a * a;
    double tSeg = denom > 1e-9 ? (e - a * d) / denom : 0;
    tSeg = std::clamp(tSeg, -half, half);
    const Eigen::Vector3d onSegment = c + tSeg * axis;
    const double tRay = std::max(0.0, (onSegment - ray.origin).dot(ray.direction));
    const Eigen::Vector3d onRay = ray.origin + tRay * ray.direction;
    if ((onRay - onSegment).norm() > radius) continue;
    if (best && best->distance < tRay) continue;
    Pick p;
    p.bone = b;
    p.distance = tRay;
    p.localOffset = R.transpose() * (onRay - c);
    best = p;
  }
  return best;
}
}  // namespace

std::optional<Pick> pickBone(const Ray& ray, const SceneDef& scene, const WorldState& state, int character) {
  size_t first = 0;
  for (int c = 0; c < character; ++c) first += scene.characters[c].def.bones.size();
  const CharacterDef& cd = scene.characters[character].def;
  if (state.bodies.size() < first + cd.bones.size()) return std::nullopt;
  return pickBones(ray, cd, [&](int b, Eigen::Vector3d& c, Eigen::Matrix3d& R) {
    const BodyState& s = state.bodies[first + b];
    c = {s.position[0], s.position[1], s.position[2]};
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 3; ++k) R(r, k) = s.rotation[r * 4 + k];
  });
}

}  // namespace sparring::client
