#pragma once
// One frame's input to a screen, from the keyboard and mouse (window_input.h) or from an
// input script (input_script.h): the same facts either way, so scripted tests drive the
// screens as a person does.
#include <string>
#include <vector>

#include "game/client/key_map.h"

namespace sparring::client {

// What a screen draws onto.
struct FrameView {
  long frame = 0;                 // frames drawn before this one
  int width = 1, height = 1;      // framebuffer pixels
  double now = 0;                 // the effects' clock: frame * --frame-time, else wall seconds since the start
};

struct FrameInput {
  FrameView view;
  double seconds = 0;             // to advance: --frame-time, else the wall time since the last frame (at most 0.1 s)
  bool lockstep = false;          // --frame-time: the game advances with the frames, not on its own thread
  double x = 0, y = 0;            // the pointer, framebuffer pixels, y down
  bool down[2] = {false, false};  // left, right button
  std::vector<std::string> keys;  // pressed this frame (key_map.h's names)
  HeldKeys held;
  double wheel = 0;               // scrolled this frame
};

}  // namespace sparring::client
