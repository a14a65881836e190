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

const char* kFragment = R"(#version 330 core
in vec3 worldNormal;
in vec3 worldPos;
uniform vec3 color;
uniform int lit;
out vec4 fragColor;
void main() {
  if (lit == 0) { fragColor = vec4(color, 1.0); return; }
  vec3 n = normalize(worldNormal);
  vec3 light = normalize(vec3(-0.4, 0.3, 0.85));
  float diffuse = max(dot(n, light), 0.0);
  float fill = max(dot(n, normalize(vec3(0.6, -0.5, 0.3))), 0.0) * 0.25;
  vec3 c = color * (0.28 + 0.72 * diffuse + fill);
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

Renderer::Renderer(const SceneDef& scene, Stage stage) : scene_(scene), stage_(stage) {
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
  sphere_ = makeSphere();
  cylinder_ = makeCylinder();
  cube_ = makeCube();
  glGenVertexArrays(1, &lineVao_);
  glGenBuffers(1, &lineVbo_);
  // Red and blue corners; hands a little lighter, heads skin-coloured.
  const glm::vec3 team[2] = {{0.80f, 0.18f, 0.16f}, {0.16f, 0.32f, 0.82f}};
  for (size_t c = 0; c < scene.characters.size(); ++c)
    for (const auto& bone : scene.characters[c].def.bones) {
      glm::vec3 col = team[c % 2];
      if (bone.name == "head") col = {0.87f, 0.70f, 0.58f};
      else if (bone.name.rfind("hand", 0) == 0) col = glm::mix(col, glm::vec3(0.95f), 0.15f);
      else if (bone.name == "pelvis") col *= 0.6f;
      boneColors_.push_back(col);
    }
}

Renderer::~Renderer() {
  for (Mesh* m : {&sphere_, &cylinder_, &cube_}) {
    glDeleteBuffers(1, &m->vbo);
    glDeleteVertexArrays(1, &m->vao);
  }
  glDeleteBuffers(1, &lineVbo_);
  glDeleteVertexArrays(1, &lineVao_);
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
  glViewport(0, 0, width, height);
  glClearColor(0.10f, 0.11f, 0.13f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glUseProgram(program_);
  viewProj_ = projection * view;
  glUniformMatrix4fv(uViewProj_, 1, GL_FALSE, glm::value_ptr(viewProj_));
}

void Renderer::drawMesh(const Mesh& m, const glm::mat4& model, const glm::vec3& color, bool lit) {
  glUniformMatrix4fv(uModel_, 1, GL_FALSE, glm::value_ptr(model));
  glUniform3fv(uColor_, 1, glm::value_ptr(color));
  glUniform1i(uLit_, lit ? 1 : 0);
  glBindVertexArray(m.vao);
  glDrawArrays(GL_TRIANGLES, 0, m.count);
}

void Renderer::drawScene(const WorldState& previous, const WorldState& current, double alpha) {
  if (stage_ == Stage::Ground) {
    // Tiles of 1 m, so that walking reads as motion against the ground.
    const int cx = static_cast<int>(std::floor(groundX_)), cy = static_cast<int>(std::floor(groundY_));
    for (int x = cx - 15; x < cx + 15; ++x)
      for (int y = cy - 15; y < cy + 15; ++y)
        drawMesh(cube_, glm::scale(glm::translate(glm::mat4(1), {x + 0.5f, y + 0.5f, -0.05f}), {1, 1, 0.1f}),
                 ((x + y) & 1) == 0 ? glm::vec3(0.30f, 0.32f, 0.34f) : glm::vec3(0.22f, 0.23f, 0.25f));
  } else {
    // The ring: a floor, a canvas and four corner posts.
    drawMesh(cube_, glm::scale(glm::translate(glm::mat4(1), {0.45f, 0, -0.05f}), {8, 8, 0.1f}), {0.22f, 0.23f, 0.25f});
    drawMesh(cube_, glm::scale(glm::translate(glm::mat4(1), {0.45f, 0, 0.005f}), {3.2f, 3.2f, 0.01f}),
             {0.55f, 0.55f, 0.60f});
    for (float x : {-1.15f, 2.05f})
      for (float y : {-1.6f, 1.6f})
        drawMesh(cylinder_, glm::scale(glm::translate(glm::mat4(1), {x, y, 0.6f}), {0.05f, 0.05f, 1.2f}),
                 {0.75f, 0.75f, 0.78f});
  }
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

void Renderer::drawMarker(const glm::vec3& position, float radius, const glm::vec3& color) {
  drawMesh(sphere_, glm::scale(glm::translate(glm::mat4(1), position), glm::vec3(radius)), color, false);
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
