#pragma once
// An env's world drawn into memory without a display: an EGL context on Mesa's
// surfaceless platform (software llvmpipe where there is no GPU) and a framebuffer
// object, drawn by the client's Renderer from the side-following camera of
// `sparring --view`. Gymnasium's render_mode="rgb_array" uses it (python/src/render_module.cpp).
#include <cstdint>
#include <memory>
#include <vector>

namespace sparring {
class World;
}

namespace sparring::client {

class OffscreenView {
 public:
  // Throws std::runtime_error naming what is missing when no EGL/GL 3.3 context can be
  // made (no libEGL, no Mesa driver) or the size is not 16..4096 pixels.
  OffscreenView(int width, int height);
  ~OffscreenView();
  OffscreenView(const OffscreenView&) = delete;
  OffscreenView& operator=(const OffscreenView&) = delete;

  // The world's current state, RGB, rows top to bottom: height x width x 3 bytes.
  std::vector<uint8_t> render(const World& world);
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  struct Gl;
  int width_, height_;
  std::unique_ptr<Gl> gl_;
};

}  // namespace sparring::client
