#pragma once
// Draws a scene's bodies as lit, shaded shapes (OpenGL 3.3 core), plus the ring,
// markers and lines. Bodies are drawn from two captured states interpolated, so
// motion is smooth at the display rate whatever the simulation rate. The sun casts
// shadows through a shadow map (a depth pass from the light before each frame's
// scene), so that depth reads; without framebuffer support the scene is drawn unshadowed.
#include <glm/glm.hpp>
#include <string>
#include <vector>

#include "engine/scene_def.h"
#include "engine/world_state.h"
#include "game/client/gl.h"

namespace sparring::client {

struct Mesh {
  GLuint vao = 0, vbo = 0;
  GLsizei count = 0;
};

// The current framebuffer as an RGB PNG; false if the file cannot be written.
bool writeScreenshot(const std::string& path, int width, int height);

class Renderer {
 public:
  // Throws std::runtime_error with the GL error log if shaders fail.
  // stage: the boxing ring, or plain ground with a tile grid (gait scenes).
  enum class Stage { Ring, Ground };
  // shadows: false skips the shadow map (slow software GL).
  explicit Renderer(const SceneDef& scene, Stage stage = Stage::Ring, bool shadows = true);
  ~Renderer();

  void beginFrame(int width, int height, const glm::mat4& view, const glm::mat4& projection);
  // alpha in [0, 1]: 0 draws `previous`, 1 draws `current`.
  void drawScene(const WorldState& previous, const WorldState& current, double alpha);
  // Ground stage: the tiles are laid around this point (follow the camera's focus).
  void setGroundCentre(double x, double y) { groundX_ = x, groundY_ = y; }
  // An unlit sphere. onTop draws it through whatever is in front (a hit flash behind a
  // body must still show: it is how a player sees a punch land on his own boxer).
  void drawMarker(const glm::vec3& position, float radius, const glm::vec3& color, bool onTop = false);
  void drawPath(const std::vector<glm::vec3>& points, const glm::vec3& color);

  // Body world transform of the interpolated state (for picking).
  static glm::mat4 bodyTransform(const BodyState& a, const BodyState& b, double alpha);

 private:
  void drawMesh(const Mesh& m, const glm::mat4& model, const glm::vec3& color, bool lit = true, int pattern = 0);
  // The floor and canvas (receive shadows), the posts and ropes (also cast them).
  void drawStage(bool floors);
  void drawBodies(const WorldState& previous, const WorldState& current, double alpha);
  void drawRope(const glm::vec3& from, const glm::vec3& to, float radius, const glm::vec3& color);
  void createShadowMap();
  glm::mat4 lightViewProj() const;

  SceneDef scene_;
  Stage stage_;
  double groundX_ = 0, groundY_ = 0;
  GLuint program_ = 0, lineVao_ = 0, lineVbo_ = 0;
  GLint uModel_, uViewProj_, uColor_, uLit_, uPattern_, uShadows_, uLightViewProj_, uShadowMap_, uCanvasCentre_;
  GLuint shadowFbo_ = 0, shadowTexture_ = 0;
  static constexpr int kShadowSize = 1024;
  int width_ = 0, height_ = 0;
  Mesh sphere_, cylinder_, cube_;
  glm::mat4 viewProj_{1.0f};
  std::vector<glm::vec3> boneColors_;
};

}  // namespace sparring::client
