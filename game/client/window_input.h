#pragma once
// The keyboard and mouse as a frame's input: key presses as edges under key_map.h's
// names, the held keys, the pointer in framebuffer pixels (kept while Dear ImGui has
// the mouse) and the wheel. Construct it before Dear ImGui's GLFW backend, which
// chains the scroll callback installed here.
#include "game/client/frame_input.h"

struct GLFWwindow;

namespace sparring::client {

class WindowInput {
 public:
  explicit WindowInput(GLFWwindow* window);
  void poll(FrameInput& in);

 private:
  GLFWwindow* window_;
  bool was_[512] = {};
  double x_ = 0, y_ = 0;
  bool down_[2] = {false, false};
};

}  // namespace sparring::client
