#include "game/client/renderer.h"

#include <stb_image_write.h>

#include <cmath>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <stdexcept>

namespace sparring::client {

bool writeScreenshot(const std::string& path, int w, int h) {
  std::vector<unsigned char> pixels(size_t(w) * h * 3);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, w, h, GL_RGB, GL_UNSIGNED_BYTE, pixels.data());
  stbi_flip_vertically_on_write(1);
  return stbi_write_png(path.c_str(), w, h, 3, pixels.data(), w * 3) != 0;
}


namespace {

const char* kVertex = R"(#version 330 core
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
uniform mat4 model;
uniform mat4 viewProj;
out vec3 worldNormal;
out vec3 worldPos;
void main() {
  vec4 p = model * vec4(position, 1.0);
  worldPos = p.xyz;
  worldNormal = mat3(transpose(inverse(model))) * normal;
  gl_Position = viewProj * p;
})";

// Lit by one sun (which casts the shadow map's shadows) and a weak fill. pattern 1
// marks the ring's canvas: a faint grid, a centre circle and a darker border.
const char* kFragment = R"(#version 330 core
in vec3 worldNormal;
in vec3 worldPos;
uniform vec3 color;
uniform int lit;
uniform int pattern;
uniform int shadows;
uniform mat4 lightViewProj;
uniform sampler2D shadowMap;
uniform vec2 canvasCentre;
out vec4 fragColor;
float shadowAt(vec3 p, float slope) {
  vec4 l = lightViewProj * vec4(p, 1.0);
  vec3 q = l.xyz / l.w * 0.5 + 0.5;
  if (q.x < 0.0 || q.x > 1.0 || q.y < 0.0 || q.y > 1.0 || q.z > 1.0) return 0.0;
  float bias = 0.0015 + 0.004 * slope;
  vec2 texel = 1.0 / vec2(textureSize(shadowMap, 0));
  float dark = 0.0;
  for (int x = -1; x <= 1; ++x)
    for (int y = -1; y <= 1; ++y)
      dark += q.z - bias > texture(shadowMap, q.xy + vec2(x, y) * texel).r ? 1.0 : 0.0;
  return dark / 9.0;
}
void main() {
  if (lit == 0) { fragColor = vec4(color, 1.0); return; }
  vec3 n = normalize(worldNormal);
  vec3 light = normalize(vec3(-0.4, 0.3, 0.85));
  float diffuse = max(dot(n, light), 0.0);
  if (shadows == 1) diffuse *= 1.0 - 0.7 * shadowAt(worldPos, 1.0 - diffuse);
  float fill = max(dot(n, normalize(vec3(0.6, -0.5, 0.3))), 0.0) * 0.25;
  vec3 base = color;
  if (pattern == 1) {
    vec2 local = worldPos.xy - canvasCentre;
    vec2 g = abs(fract(local * 2.0) - 0.5);
    base *= 1.0 - 0.10 * smoothstep(0.46, 0.5, max(g.x, g.y));
    base *= 1.0 - 0.18 * (1.0 - smoothstep(0.0, 0.02, abs(length(local) - 0.45)));
    base *= 1.0 - 0.35 * smoothstep(1.45, 1.5, max(abs(local.x), abs(local.y)));
  }
  vec3 c = base * (0.28 + 0.72 * diffuse + fill);
  fragColor = vec4(pow(c, vec3(1.0 / 1.1)), 1.0);
})";

GLuint compile(GLenum type, const char* source) {
  GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &source, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[1024];
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    throw std::runtime_error(std::string("shader compile failed: ") + log);
  }
  return s;
}

Mesh upload(const std::vector<float>& interleaved) {
  Mesh m;
  glGenVertexArrays(1, &m.vao);
  glGenBuffers(1, &m.vbo);
  glBindVertexArray(m.vao);
  glBindBuffer(GL_ARRAY_BUFFER, m.vbo);
  glBufferData(GL_ARRAY_BUFFER, interleaved.size() * sizeof(float), interleaved.data(), GL_STATIC_DRAW);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), nullptr);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), reinterpret_cast<void*>(3 * sizeof(float)));
  glEnableVertexAttribArray(1);
  m.count = static_cast<GLsizei>(interleaved.size() / 6);
  return m;
}

void push(std::vector<float>& v, glm::vec3 p, glm::vec3 n) {
  v.insert(v.end(), {p.x, p.y, p.z, n.x, n.y, n.z});
}

Mesh makeSphere(int slices = 24, int stacks = 16) {
  std::vector<float> v;
  auto at = [&](int i, int j) {
    const float th = float(M_PI) * j / stacks, ph = 2 * float(M_PI) * i / slices;
    return glm::vec3(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
  };
  for (int j = 0; j < stacks; ++j)
    for (int i = 0; i < slices; ++i) {
      glm::vec3 a = at(i, j), b = at(i + 1, j), c = at(i + 1, j + 1), d = at(i, j + 1);
      for (glm::vec3 p : {a, b, c, a, c, d}) push(v, p, p);
    }
  return upload(v);
}

Mesh makeCylinder(int slices = 24) {  // radius 1, z from -0.5 to 0.5, open ends
  std::vector<float> v;
  for (int i = 0; i < slices; ++i) {
    const float a0 = 2 * float(M_PI) * i / slices, a1 = 2 * float(M_PI) * (i + 1) / slices;
    glm::vec3 n0(std::cos(a0), std::sin(a0), 0), n1(std::cos(a1), std::sin(a1), 0);
    glm::vec3 p0 = n0 + glm::vec3(0, 0, -0.5f), p1 = n1 + glm::vec3(0, 0, -0.5f);
    glm::vec3 p2 = n1 + glm::vec3(0, 0, 0.5f), p3 = n0 + glm::vec3(0, 0, 0.5f);
    push(v, p0, n0), push(v, p1, n1), push(v, p2, n1), push(v, p0, n0), push(v, p2, n1), push(v, p3, n0);
  }
  return upload(v);
}

Mesh makeCube() {  // -0.5..0.5
  std::vector<float> v;
  for (int axis = 0; axis < 3; ++axis)
    for (float side : {-1.0f, 1.0f}) {
      glm::vec3 n(0), u(0), w(0);
      n[axis] = side;
      u[(axis + 1) % 3] = 1;
      w[(axis + 2) % 3] = 1;
      glm::vec3 c = 0.5f * n;
      glm::vec3 q[4] = {c - 0.5f * u - 0.5f * w, c + 0.5f * u - 0.5f * w, c + 0.5f * u + 0.5f * w, c - 0.5f * u + 0.5f * w};
      for (int k : {0, 1, 2, 0, 2, 3}) push(v, q[k], n);
    }
  return upload(v);
}

}  // namespace

Renderer::Renderer(const SceneDef& scene, Stage stage, bool shadows) : scene_(scene), stage_(stage) {
  program_ = glCreateProgram();
  GLuint vs = compile(GL_VERTEX_SHADER, kVertex), fs = compile(GL_FRAGMENT_SHADER, kFragment);
  glAttachShader(program_, vs);
  glAttachShader(program_, fs);
  glLinkProgram(program_);
  GLint ok = 0;
  glGetProgramiv(program_, GL_LINK_STATUS, &ok);
  if (!ok) throw std::runtime_error("shader link failed");
  glDeleteShader(vs);
  glDeleteShader(fs);
  uModel_ = glGetUniformLocation(program_, "model");
  uViewProj_ = glGetUniformLocation(program_, "viewProj");
  uColor_ = glGetUniformLocation(program_, "color");
  uLit_ = glGetUniformLocation(program_, "lit");
  uPattern_ = glGetUniformLocation(program_, "pattern");
  uShadows_ = glGetUniformLocation(program_, "shadows");
  uLightViewProj_ = glGetUniformLocation(program_, "lightViewProj");
  uShadowMap_ = glGetUniformLocation(program_, "shadowMap");
  uCanvasCentre_ = glGetUniformLocation(program_, "canvasCentre");
  if (shadows) createShadowMap();
  sphere_ = makeSphere();
  cylinder_ = makeCylinder();
  cube_ = makeCube();
  glGenVertexArrays(1, &lineVao_);
  glGenBuffers(1, &lineVbo_);
  // Red and blue corners: glossy gloves in a deeper shade, heads skin-coloured.
  const glm::vec3 team[2] = {{0.80f, 0.18f, 0.16f}, {0.16f, 0.32f, 0.82f}};
  const glm::vec3 gloves[2] = {{0.62f, 0.04f, 0.05f}, {0.05f, 0.10f, 0.52f}};
  for (size_t c = 0; c < scene.characters.size(); ++c)
    for (const auto& bone : scene.characters[c].def.bones) {
      glm::vec3 col = team[c % 2];
      if (bone.name == "head") col = {0.87f, 0.70f, 0.58f};
      else if (bone.name.rfind("hand", 0) == 0) col = gloves[c % 2];
      else if (bone.name == "pelvis") col *= 0.6f;
      boneColors_.push_back(col);
    }
}

void Renderer::createShadowMap() {
  GLint previous = 0;
  glGetIntegerv(GL_FRAMEBUFFER_BINDING, &previous);
  glGenTextures(1, &shadowTexture_);
  glBindTexture(GL_TEXTURE_2D, shadowTexture_);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_DEPTH_COMPONENT24, kShadowSize, kShadowSize, 0, GL_DEPTH_COMPONENT, GL_FLOAT, nullptr);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  glGenFramebuffers(1, &shadowFbo_);
  glBindFramebuffer(GL_FRAMEBUFFER, shadowFbo_);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, shadowTexture_, 0);
  glDrawBuffer(GL_NONE);
  glReadBuffer(GL_NONE);
  const bool complete = glCheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
  glBindFramebuffer(GL_FRAMEBUFFER, static_cast<GLuint>(previous));
  if (!complete) {  // no shadows rather than no picture
    glDeleteFramebuffers(1, &shadowFbo_);
    glDeleteTextures(1, &shadowTexture_);
    shadowFbo_ = shadowTexture_ = 0;
  }
}

glm::mat4 Renderer::lightViewProj() const {
  // The sun's direction as the shader lights with; an orthographic box over the ring (or the walker).
  const glm::vec3 toSun = glm::normalize(glm::vec3(-0.4f, 0.3f, 0.85f));
  const glm::vec3 centre = stage_ == Stage::Ring ? glm::vec3(0.45f, 0, 0.8f) : glm::vec3(float(groundX_), float(groundY_), 0.8f);
  const glm::mat4 view = glm::lookAt(centre + 8.0f * toSun, centre, glm::vec3(0, 0, 1));
  return glm::ortho(-3.5f, 3.5f, -3.5f, 3.5f, 1.0f, 16.0f) * view;
}

Renderer::~Renderer() {
  for (Mesh* m : {&sphere_, &cylinder_, &cube_}) {
    glDeleteBuffers(1, &m->vbo);
    glDeleteVertexArrays(1, &m->vao);
  }
  glDeleteBuffers(1, &lineVbo_);
  glDeleteVertexArrays(1, &lineVao_);
  if (shadowFbo_) glDeleteFramebuffers(1, &shadowFbo_);
  if (shadowTexture_) glDeleteTextures(1, &shadowTexture_);
  glDeleteProgram(program_);
}

glm::mat4 Renderer::bodyTransform(const BodyState& a, const BodyState& b, double alpha) {
  const float t = static_cast<float>(alpha);
  glm::vec3 pa(a.position[0], a.position[1], a.position[2]), pb(b.position[0], b.position[1], b.position[2]);
  glm::quat qa(float(a.quaternion[0]), float(a.quaternion[1]), float(a.quaternion[2]), float(a.quaternion[3]));
  glm::quat qb(float(b.quaternion[0]), float(b.quaternion[1]), float(b.quaternion[2]), float(b.quaternion[3]));
  glm::mat4 m = glm::mat4_cast(glm::slerp(qa, qb, t));
  m[3] = glm::vec4(glm::mix(pa, pb, t), 1.0f);
  return m;
}

void Renderer::beginFrame(int width, int height, const glm::mat4& view, const glm::mat4& projection) {
  width_ = width, height_ = height;
  glViewport(0, 0, width, height);
  glClearColor(0.10f, 0.11f, 0.13f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glUseProgram(program_);
  viewProj_ = projection * view;
  glUniformMatrix4fv(uViewProj_, 1, GL_FALSE, glm::value_ptr(viewProj_));
}

void Renderer::drawMesh(const Mesh& m, const glm::mat4& model, const glm::vec3& color, bool lit, int pattern) {
  glUniformMatrix4fv(uModel_, 1, GL_FALSE, glm::value_ptr(model));
  glUniform3fv(uColor_, 1, glm::value_ptr(color));
  glUniform1i(uLit_, lit ? 1 : 0);
  glUniform1i(uPattern_, pattern);
  glBindVertexArray(m.vao);
  glDrawArrays(GL_TRIANGLES, 0, m.count);
}

void Renderer::drawScene(const WorldState& previous, const WorldState& current, double alpha) {
  const glm::mat4 light = lightViewProj();
  glUniform1i(uShadows_, 0);
  if (shadowFbo_) {
    // Depth from the sun: what casts shadows (the boxers, posts and ropes; not the floors).
    GLint target = 0;
    glGetIntegerv(GL_FRAMEBUFFER_BINDING, &target);
    glBindFramebuffer(GL_FRAMEBUFFER, shadowFbo_);
    glViewport(0, 0, kShadowSize, kShadowSize);
    glClear(GL_DEPTH_BUFFER_BIT);
    glUniformMatrix4fv(uViewProj_, 1, GL_FALSE, glm::value_ptr(light));
    drawStage(false);
    drawBodies(previous, current, alpha);
    glBindFramebuffer(GL_FRAMEBUFFER, static_cast<GLuint>(target));
    glViewport(0, 0, width_, height_);
    glUniformMatrix4fv(uViewProj_, 1, GL_FALSE, glm::value_ptr(viewProj_));
    glActiveTexture(GL_TEXTURE1);
    glBindTexture(GL_TEXTURE_2D, shadowTexture_);
    glActiveTexture(GL_TEXTURE0);
    glUniform1i(uShadowMap_, 1);
    glUniformMatrix4fv(uLightViewProj_, 1, GL_FALSE, glm::value_ptr(light));
    glUniform1i(uShadows_, 1);
  }
  drawStage(true);
  drawBodies(previous, current, alpha);
  glUniform1i(uShadows_, 0);
}

void Renderer::drawRope(const glm::vec3& from, const glm::vec3& to, float radius, const glm::vec3& color) {
  const glm::vec3 d = to - from;
  const float length = glm::length(d);
  const glm::vec3 axis = glm::cross(glm::vec3(0, 0, 1), d / length);
  glm::mat4 m = glm::translate(glm::mat4(1), 0.5f * (from + to));
  if (glm::length(axis) > 1e-6f) m = glm::rotate(m, std::acos(glm::clamp(d.z / length, -1.0f, 1.0f)), glm::normalize(axis));
  drawMesh(cylinder_, glm::scale(m, {radius, radius, length}), color);
}

void Renderer::drawStage(bool floors) {
  if (stage_ == Stage::Ground) {
    if (!floors) return;
    // Tiles of 1 m, so that walking reads as motion against the ground.
    const int cx = static_cast<int>(std::floor(groundX_)), cy = static_cast<int>(std::floor(groundY_));
    for (int x = cx - 15; x < cx + 15; ++x)
      for (int y = cy - 15; y < cy + 15; ++y)
        drawMesh(cube_, glm::scale(glm::translate(glm::mat4(1), {x + 0.5f, y + 0.5f, -0.05f}), {1, 1, 0.1f}),
                 ((x + y) & 1) == 0 ? glm::vec3(0.30f, 0.32f, 0.34f) : glm::vec3(0.22f, 0.23f, 0.25f));
    return;
  }
  // The ring: a floor, a canvas (grid, centre circle, border), four posts with corner
  // pads (red and blue corners) and three ropes a side.
  const glm::vec2 centre(0.45f, 0);
  if (floors) {
    drawMesh(cube_, glm::scale(glm::translate(glm::mat4(1), {centre.x, centre.y, -0.05f}), {8, 8, 0.1f}), {0.20f, 0.21f, 0.23f});
    glUniform2f(uCanvasCentre_, centre.x, centre.y);
    drawMesh(cube_, glm::scale(glm::translate(glm::mat4(1), {centre.x, centre.y, 0.005f}), {3.2f, 3.2f, 0.01f}),
             {0.62f, 0.62f, 0.66f}, true, 1);
  }
  const float xs[2] = {-1.15f, 2.05f}, ys[2] = {-1.6f, 1.6f};
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) {
      drawMesh(cylinder_, glm::scale(glm::translate(glm::mat4(1), {xs[i], ys[j], 0.6f}), {0.05f, 0.05f, 1.2f}), {0.75f, 0.75f, 0.78f});
      // Pads: red behind red (low x), blue behind blue, white on the neutral corners.
      const glm::vec3 pad = i == j ? (i == 0 ? glm::vec3(0.75f, 0.12f, 0.12f) : glm::vec3(0.12f, 0.2f, 0.75f)) : glm::vec3(0.85f);
      drawMesh(cylinder_, glm::scale(glm::translate(glm::mat4(1), {xs[i], ys[j], 0.75f}), {0.075f, 0.075f, 0.7f}), pad);
    }
  const glm::vec3 ropeColors[3] = {{0.80f, 0.15f, 0.15f}, {0.90f, 0.90f, 0.90f}, {0.15f, 0.25f, 0.80f}};
  const float heights[3] = {1.05f, 0.75f, 0.45f};
  const glm::vec2 corners[4] = {{xs[0], ys[0]}, {xs[1], ys[0]}, {xs[1], ys[1]}, {xs[0], ys[1]}};
  for (int k = 0; k < 4; ++k) {
    const glm::vec2 a = corners[k], b = corners[(k + 1) % 4];
    for (int r = 0; r < 3; ++r) drawRope({a, heights[r]}, {b, heights[r]}, 0.018f, ropeColors[r]);
  }
}

void Renderer::drawBodies(const WorldState& previous, const WorldState& current, double alpha) {
  size_t body = 0;
  for (const auto& placement : scene_.characters) {
    for (const auto& bone : placement.def.bones) {
      if (body >= current.bodies.size() || body >= previous.bodies.size()) return;
      const glm::mat4 m = bodyTransform(previous.bodies[body], current.bodies[body], alpha);
      const glm::vec3 col = boneColors_[body];
      const auto& s = bone.shape;
      switch (s.type) {
        case ShapeType::Sphere: drawMesh(sphere_, glm::scale(m, glm::vec3(float(s.radius))), col); break;
        case ShapeType::Box:
          drawMesh(cube_, glm::scale(m, glm::vec3(float(s.size.x()), float(s.size.y()), float(s.size.z()))), col);
          break;
        case ShapeType::Capsule: {
          const float r = float(s.radius), half = float(s.length) / 2;
          drawMesh(cylinder_, glm::scale(m, {r, r, float(s.length)}), col);
          drawMesh(sphere_, glm::scale(glm::translate(m, {0, 0, half}), glm::vec3(r)), col);
          drawMesh(sphere_, glm::scale(glm::translate(m, {0, 0, -half}), glm::vec3(r)), col);
          break;
        }
      }
      ++body;
    }
  }
}

void Renderer::drawMarker(const glm::vec3& position, float radius, const glm::vec3& color, bool onTop) {
  if (onTop) glDisable(GL_DEPTH_TEST);
  drawMesh(sphere_, glm::scale(glm::translate(glm::mat4(1), position), glm::vec3(radius)), color, false);
  if (onTop) glEnable(GL_DEPTH_TEST);
}

void Renderer::drawPath(const std::vector<glm::vec3>& points, const glm::vec3& color) {
  if (points.size() < 2) return;
  glBindVertexArray(lineVao_);
  glBindBuffer(GL_ARRAY_BUFFER, lineVbo_);
  std::vector<float> v;
  for (const auto& p : points) v.insert(v.end(), {p.x, p.y, p.z, 0, 0, 1});
  glBufferData(GL_ARRAY_BUFFER, v.size() * sizeof(float), v.data(), GL_DYNAMIC_DRAW);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), nullptr);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), reinterpret_cast<void*>(3 * sizeof(float)));
  glEnableVertexAttribArray(1);
  glUniformMatrix4fv(uModel_, 1, GL_FALSE, glm::value_ptr(glm::mat4(1)));
  glUniform3fv(uColor_, 1, glm::value_ptr(color));
  glUniform1i(uLit_, 0);
  glLineWidth(3.0f);
  glDrawArrays(GL_LINE_STRIP, 0, static_cast<GLsizei>(points.size()));
}

}  // namespace sparring::client
