#include "game/client/window_input.h"

#include <GLFW/glfw3.h>
#include <imgui.h>

#include <algorithm>

namespace sparring::client {

namespace {

double scrolled = 0;  // GLFW's callback has no user data of ours here: one window per process

struct NamedKey {
  int glfw;
  const char* name;
};
constexpr NamedKey kKeys[] = {
    {GLFW_KEY_P, "p"},         {GLFW_KEY_R, "r"},      {GLFW_KEY_F1, "f1"},   {GLFW_KEY_F5, "f5"},
    {GLFW_KEY_M, "m"},         {GLFW_KEY_ESCAPE, "esc"}, {GLFW_KEY_SPACE, "space"}, {GLFW_KEY_COMMA, ","},
    {GLFW_KEY_PERIOD, "."},    {GLFW_KEY_HOME, "home"}, {GLFW_KEY_E, "e"},     {GLFW_KEY_F, "f"},
    {GLFW_KEY_G, "g"},         {GLFW_KEY_1, "1"},      {GLFW_KEY_2, "2"},     {GLFW_KEY_3, "3"},
    {GLFW_KEY_4, "4"},         {GLFW_KEY_5, "5"},
};

}  // namespace

WindowInput::WindowInput(GLFWwindow* window) : window_(window) {
  glfwSetScrollCallback(window, [](GLFWwindow*, double, double dy) { scrolled += dy; });
}

void WindowInput::poll(FrameInput& in) {
  const ImGuiIO& io = ImGui::GetIO();
  if (!io.WantCaptureMouse) {
    double cx, cy;
    glfwGetCursorPos(window_, &cx, &cy);
    int ww, wh;
    glfwGetWindowSize(window_, &ww, &wh);
    x_ = cx * in.view.width / std::max(1, ww);
    y_ = cy * in.view.height / std::max(1, wh);
    for (int b = 0; b < 2; ++b)
      down_[b] = glfwGetMouseButton(window_, b == 0 ? GLFW_MOUSE_BUTTON_LEFT : GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS;
  }
  in.x = x_, in.y = y_;
  in.down[0] = down_[0], in.down[1] = down_[1];
  in.wheel += scrolled;
  scrolled = 0;
  if (io.WantCaptureKeyboard) return;
  const auto held = [&](int key) { return glfwGetKey(window_, key) == GLFW_PRESS; };
  for (const NamedKey& k : kKeys) {
    const bool down = held(k.glfw);
    if (down && !was_[k.glfw]) in.keys.push_back(k.name);
    was_[k.glfw] = down;
  }
  in.held.guard = held(GLFW_KEY_G);
  in.held.orbitLeft = held(GLFW_KEY_LEFT), in.held.orbitRight = held(GLFW_KEY_RIGHT);
  in.held.zoomIn = held(GLFW_KEY_EQUAL), in.held.zoomOut = held(GLFW_KEY_MINUS);
}

}  // namespace sparring::client
