#pragma once
// Scripted input for tests and demos: one event per line, `FRAME EVENT ARGS`, with
// window coordinates normalised to [0, 1] (x right, y down). Events:
//   down left|right X Y     press a mouse button at a point
//   move X Y                move the pointer
//   up left|right           release a button
//   key NAME                press a key: g (guard), p (pause), r (rematch), 1-5 (speed), f1 (debug)
//   wheel DELTA             scroll (moves the target plane)
//   wait tick N             hold the script's clock until the match (practice, networked
//                           or watched) has played N ticks: later frames count from then,
//                           and so does --frames, so a script never races the wall clock
// Blank lines and lines starting with # are ignored.
#include <string>
#include <vector>

namespace sparring::client {

struct ScriptEvent {
  long frame = 0;
  std::string type, arg;
  double x = 0, y = 0;
};

// Throws std::runtime_error "FILE:LINE: problem" on a malformed script.
std::vector<ScriptEvent> loadInputScript(const std::string& path);

}  // namespace sparring::client
