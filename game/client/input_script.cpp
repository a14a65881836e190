#include "game/client/input_script.h"

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace sparring::client {

std::vector<ScriptEvent> loadInputScript(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open input script");
  std::vector<ScriptEvent> events;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (line.empty() || line[0] == '#' || line.find_first_not_of(" \t\r") == std::string::npos) continue;
    auto fail = [&](const std::string& problem) {
      throw std::runtime_error(path + ":" + std::to_string(number) + ": " + problem);
    };
    std::istringstream words(line);
    ScriptEvent e;
    if (!(words >> e.frame) || e.frame < 0) fail("expected a frame number first");
    if (!(words >> e.type)) fail("expected an event after the frame number");
    auto point = [&] {
      if (!(words >> e.x >> e.y) || e.x < 0 || e.x > 1 || e.y < 0 || e.y > 1) fail("expected X Y within [0, 1]");
    };
    if (e.type == "down" || e.type == "up") {
      if (!(words >> e.arg) || (e.arg != "left" && e.arg != "right")) fail("expected left or right");
      if (e.type == "down") point();
    } else if (e.type == "move") {
      point();
    } else if (e.type == "key") {
      if (!(words >> e.arg)) fail("expected a key name");
      if (!isKeyName(e.arg)) fail("unknown key '" + e.arg + "' (keys are named as in game/client/key_map.h)");
    } else if (e.type == "wheel") {
      if (!(words >> e.x)) fail("expected a scroll amount");
    } else if (e.type == "wait") {
      if (!(words >> e.arg) || e.arg != "tick" || !(words >> e.x) || e.x < 0 || e.x != std::floor(e.x))
        fail("expected wait tick N (a whole tick count)");
    } else {
      fail("unknown event '" + e.type + "' (expected down, up, move, key, wheel or wait)");
    }
    if (!events.empty() && e.frame < events.back().frame) fail("frames must not go backwards");
    events.push_back(e);
  }
  return events;
}

void ScriptedInput::play(FrameInput& in, uint32_t ticksPlayed) {
  lastTick_ = ticksPlayed;
  for (; next_ < events_.size() && events_[next_].frame <= frame_; ++next_) {
    const ScriptEvent& e = events_[next_];
    if (e.type == "wait") {
      if (ticksPlayed < static_cast<uint32_t>(e.x)) {
        if (!waiting_) waitStarted_ = std::chrono::steady_clock::now();
        waiting_ = true;
        waitTick_ = static_cast<uint32_t>(e.x);
        break;
      }
      waiting_ = false;
      continue;
    }
    const int b = e.arg == "right" ? 1 : 0;
    if (e.type == "down") down_[b] = true, x_ = e.x, y_ = e.y;
    if (e.type == "move") x_ = e.x, y_ = e.y;
    if (e.type == "up") down_[b] = false;
    if (e.type == "key") {
      if (e.arg == "g") guard_ = !guard_;
      in.keys.push_back(e.arg);
    }
    if (e.type == "wheel") in.wheel += e.x;
  }
  in.x = x_ * in.view.width, in.y = y_ * in.view.height;
  in.down[0] = down_[0], in.down[1] = down_[1];
  in.held.guard = guard_;
}

bool ScriptedInput::waitedTooLong() const {
  return waiting_ && std::chrono::duration<double>(std::chrono::steady_clock::now() - waitStarted_).count() > kWaitSeconds;
}

}  // namespace sparring::client
