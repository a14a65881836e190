#include "game/client/offscreen.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <stdexcept>
#include <string>

#include "engine/world.h"
#include "game/client/follow_view.h"
#include "game/client/renderer.h"

namespace sparring::client {

namespace {
std::string eglError(const char* what) {
  char code[16];
  std::snprintf(code, sizeof code, "0x%04x", eglGetError());
  return std::string("offscreen rendering: ") + what + " failed (EGL error " + code +
         "; it needs libEGL with Mesa's surfaceless platform: apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri)";
}
}  // namespace

struct OffscreenView::Gl {
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;
  GLuint framebuffer = 0, color = 0, depth = 0;
  std::unique_ptr<Renderer> renderer;
  const SceneDef* scene = nullptr;  // the scene the renderer was made for
  void makeCurrent() const {
    if (!eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context)) throw std::runtime_error(eglError("eglMakeCurrent"));
  }
};

OffscreenView::OffscreenView(int width, int height) : width_(width), height_(height), gl_(std::make_unique<Gl>()) {
  if (width < 16 || height < 16 || width > 4096 || height > 4096)
    throw std::invalid_argument("offscreen rendering: a size of " + std::to_string(width) + "x" + std::to_string(height) +
                                " pixels (16..4096 each)");
  auto getPlatformDisplay = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (!getPlatformDisplay) throw std::runtime_error(eglError("eglGetPlatformDisplayEXT"));
  gl_->display = getPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  EGLint major = 0, minor = 0;
  if (gl_->display == EGL_NO_DISPLAY || !eglInitialize(gl_->display, &major, &minor))
    throw std::runtime_error(eglError("eglInitialize (surfaceless)"));
  if (!eglBindAPI(EGL_OPENGL_API)) throw std::runtime_error(eglError("eglBindAPI(OpenGL)"));
  const EGLint attributes[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 3, EGL_CONTEXT_OPENGL_PROFILE_MASK,
                               EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
  gl_->context = eglCreateContext(gl_->display, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, attributes);
  if (gl_->context == EGL_NO_CONTEXT) throw std::runtime_error(eglError("eglCreateContext (OpenGL 3.3 core)"));
  gl_->makeCurrent();
  glGenFramebuffers(1, &gl_->framebuffer);
  glBindFramebuffer(GL_FRAMEBUFFER, gl_->framebuffer);
  glGenRenderbuffers(1, &gl_->color);
  glBindRenderbuffer(GL_RENDERBUFFER, gl_->color);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RGB8, width, height);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, gl_->color);
  glGenRenderbuffers(1, &gl_->depth);
  glBindRenderbuffer(GL_RENDERBUFFER, gl_->depth);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, width, height);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, gl_->depth);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw std::runtime_error("offscreen rendering: the framebuffer is incomplete");
}

OffscreenView::~OffscreenView() {
  if (gl_->context != EGL_NO_CONTEXT) {
    eglMakeCurrent(gl_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, gl_->context);
    gl_->renderer.reset();  // its buffers belong to this context
    glDeleteRenderbuffers(1, &gl_->color);
    glDeleteRenderbuffers(1, &gl_->depth);
    glDeleteFramebuffers(1, &gl_->framebuffer);
    eglMakeCurrent(gl_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(gl_->display, gl_->context);
  }
  // No eglTerminate: the surfaceless display is one per process, shared by every view.
}

std::vector<uint8_t> OffscreenView::render(const World& world) {
  gl_->makeCurrent();
  glBindFramebuffer(GL_FRAMEBUFFER, gl_->framebuffer);
  const SceneDef& scene = world.def();
  if (!gl_->renderer || gl_->scene != &scene) {  // the first frame, or another world
    // Two characters are the boxing ring's; one walks on open ground (as the viewers draw them).
    gl_->renderer = std::make_unique<Renderer>(scene, scene.characters.size() == 2 ? Renderer::Stage::Ring : Renderer::Stage::Ground);
    gl_->scene = &scene;
  }
  const WorldState state = world.capture();
  const int root = scene.characters.empty() ? 0 : scene.characters[0].def.rootBone;
  const auto& p = state.bodies.at(root).position;
  FollowCamera camera;
  camera.begin(*gl_->renderer, Eigen::Vector3d(p[0], p[1], p[2]), width_, height_);
  gl_->renderer->drawScene(state, state, 1.0);
  glFinish();
  std::vector<uint8_t> bottomUp(size_t(width_) * height_ * 3), image(bottomUp.size());
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, width_, height_, GL_RGB, GL_UNSIGNED_BYTE, bottomUp.data());
  const size_t row = size_t(width_) * 3;
  for (int y = 0; y < height_; ++y) std::copy_n(bottomUp.data() + (height_ - 1 - y) * row, row, image.data() + y * row);
  return image;
}

}  // namespace sparring::client
