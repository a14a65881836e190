#pragma once
// From the mouse to the boxer's command, as the frame loop sees it each frame: a held
// button drags that hand (left button, left hand) over the target plane `depth` in
// front; over the opponent it punches the point it touches; releasing after a quick
// upward flick jabs at the opponent's head (held kJabSeconds, or until the next press,
// so that the controller, which reads the command once a tick, sees it); otherwise the boxer guards (G held) or
// stands ready. Plain data in, a command out, so it is tested without a window.
#include <glm/glm.hpp>

#include "controllers/boxer_command.h"
#include "engine/scene_def.h"
#include "engine/world_state.h"

namespace sparring::client {

struct PointerFrame {
  long frame = 0;
  double now = 0;                  // s, the frame's clock
  bool down[2] = {false, false};   // left, right button
  double x = 0, y = 0;             // framebuffer pixels, y down
  int width = 1, height = 1;       // framebuffer
  glm::mat4 view{1}, projection{1};
  double depth = 0.45;             // the target plane, m in front of the boxer
  bool guard = false;
};

class PointerCommands {
 public:
  // A flick: released within this many frames of the press, moved up at least this
  // share of the window's height.
  static constexpr long kFlickFrames = 15;
  static constexpr double kFlickShare = 0.03;

  // The command for this frame, with the opponent's bones in `state` (a captured state
  // of `scene`) as punch targets.
  BoxerCommand update(const PointerFrame& f, const SceneDef& scene, const WorldState& state, int opponent);

 private:
  bool wasDown_[2] = {false, false};
  double pressX_[2] = {0, 0}, pressY_[2] = {0, 0};
  long pressFrame_[2] = {0, 0};
  double jabUntil_ = -1;
  int jabHand_ = 0;
};

}  // namespace sparring::client
