#pragma once
// Scripted input for tests and demos: one event per line, `FRAME EVENT ARGS`, with
// window coordinates normalised to [0, 1] (x right, y down). Events:
//   down left|right X Y     press a mouse button at a point
//   move X Y                move the pointer
//   up left|right           release a button
//   key NAME                press a key, named as in key_map.h: p (pause), r (rematch), 1-5 (speed),
//                           f1 (debug), esc, ...; `key g` toggles the held guard
//   wheel DELTA             scroll (moves the target plane)
//   wait tick N             hold the script's clock until the match (practice, networked
//                           or watched) has played N ticks: later frames count from then,
//                           and so does --frames, so a script never races the wall clock
// Blank lines and lines starting with # are ignored.
#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include "game/client/frame_input.h"

namespace sparring::client {

struct ScriptEvent {
  long frame = 0;
  std::string type, arg;
  double x = 0, y = 0;
};

// Throws std::runtime_error "FILE:LINE: problem" on a malformed script.
std::vector<ScriptEvent> loadInputScript(const std::string& path);

// Plays a script into each frame's input. Its clock counts frames, and stands still while
// a `wait tick N` waits, so that --frames counts the script's frames too.
class ScriptedInput {
 public:
  static constexpr double kWaitSeconds = 120;  // a wait longer than this gives up

  explicit ScriptedInput(std::vector<ScriptEvent> events) : events_(std::move(events)) {}
  // This frame's events into `in` (the pointer in in.view's pixels), up to a wait
  // for more than `ticksPlayed`.
  void play(FrameInput& in, uint32_t ticksPlayed);
  void endFrame() { frame_ += waiting_ ? 0 : 1; }
  long frame() const { return frame_; }
  bool waiting() const { return waiting_; }
  bool waitedTooLong() const;
  // What the wait waits for, and how far the match got: for the message when it gives up.
  uint32_t waitingForTick() const { return waitTick_; }
  uint32_t lastTickSeen() const { return lastTick_; }

 private:
  std::vector<ScriptEvent> events_;
  size_t next_ = 0;
  long frame_ = 0;
  bool waiting_ = false;
  std::chrono::steady_clock::time_point waitStarted_;
  uint32_t waitTick_ = 0, lastTick_ = 0;
  double x_ = 0, y_ = 0;
  bool down_[2] = {false, false}, guard_ = false;
};

}  // namespace sparring::client
