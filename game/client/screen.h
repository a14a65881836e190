#pragma once
// A screen of the client: the start menu, a practice match, a networked match, a watched
// match, a replay or one of the three viewers. Each frame the app (client_app.h) hands the
// screen that frame's input, then has it draw: its 3D scene, then its overlays (Dear
// ImGui's frame has begun by then). A screen asks for another through the Navigator; the
// change happens between frames.
#include <cstdint>
#include <optional>
#include <string>

#include "game/client/frame_input.h"
#include "game/client/net_session.h"
#include "game/client/replay_playback.h"

namespace sparring::client {

class Screen {
 public:
  virtual ~Screen() = default;
  virtual void update(const FrameInput& input) = 0;
  virtual void draw(const FrameView& view) = 0;
  // The ticks the match on screen has played (an input script's `wait tick N`).
  virtual uint32_t ticksPlayed() const { return 0; }
  // The networked match on screen, if any (the report's net_* fields).
  virtual const NetSession* network() const { return nullptr; }
};

class Navigator {
 public:
  virtual ~Navigator() = default;
  virtual void showMenu(const std::string& problem = "") = 0;
  // Practice against the AI: a rematch, or from a replay's moment.
  virtual void playPractice(const std::optional<ReplayReentry>& from = std::nullopt) = 0;
  virtual void playNetwork(const NetSessionOptions& params) = 0;  // host, join or watch
  virtual void quit(int exitCode = 0) = 0;
};

}  // namespace sparring::client
