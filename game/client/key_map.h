#pragma once
// Which key does what on which screen. Keys are named as input scripts name them ("p",
// "f1", "esc", "1"); the window maps the keyboard onto the same names (window_input.cpp),
// so a script and a person press the same keys. Held keys (G to guard, the arrows to
// orbit, +/- to zoom) are states, not presses: see HeldKeys.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace sparring::client {

enum class KeyScreen { Match, Replay, Cycle, Policy };

enum class KeyAction {
  Pause, Speed, Leave,                       // every screen
  Rematch, Debug, SaveReplay, Sound,         // a match
  SeekBack, SeekForward, SeekStart, Reenter, // a replay
  PushSide, PushBehind, Restart,             // a policy
};

struct KeyBinding {
  std::string_view key;
  KeyAction action;
  int speed = -1;  // Speed: which of the screen's five speeds (0-4)
};

// What `key` does on `screen`; none if nothing.
std::optional<KeyBinding> bindingFor(KeyScreen screen, std::string_view key);

// Every key any screen binds, and the held ones ("g", "left", "right", "+", "-"): the
// names an input script may press.
const std::vector<std::string_view>& keyNames();
bool isKeyName(std::string_view key);

// The keys held down this frame.
struct HeldKeys {
  bool guard = false;                       // G (a script toggles it with `key g`)
  bool orbitLeft = false, orbitRight = false;
  bool zoomIn = false, zoomOut = false;
};

// One line of help for the screen's HUD, from the same table.
std::string keyHelp(KeyScreen screen);

}  // namespace sparring::client
