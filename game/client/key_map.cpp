#include "game/client/key_map.h"

#include <algorithm>
#include <cctype>

namespace sparring::client {

namespace {

struct Row {
  KeyScreen screen;
  KeyBinding binding;
};

using A = KeyAction;
using S = KeyScreen;

// One row per key and screen: the only place a key's meaning is written.
constexpr Row kRows[] = {
    {S::Match, {"p", A::Pause}},        {S::Match, {"r", A::Rematch}},      {S::Match, {"f1", A::Debug}},
    {S::Match, {"f5", A::SaveReplay}},  {S::Match, {"m", A::Sound}},        {S::Match, {"esc", A::Leave}},
    {S::Replay, {"p", A::Pause}},       {S::Replay, {"space", A::Pause}},   {S::Replay, {",", A::SeekBack}},
    {S::Replay, {".", A::SeekForward}}, {S::Replay, {"home", A::SeekStart}}, {S::Replay, {"e", A::Reenter}},
    {S::Replay, {"esc", A::Leave}},
    {S::Cycle, {"p", A::Pause}},        {S::Cycle, {"space", A::Pause}},    {S::Cycle, {"esc", A::Leave}},
    {S::Policy, {"p", A::Pause}},       {S::Policy, {"space", A::Pause}},   {S::Policy, {"f", A::PushSide}},
    {S::Policy, {"g", A::PushBehind}},  {S::Policy, {"r", A::Restart}},     {S::Policy, {"esc", A::Leave}},
};

constexpr std::string_view kSpeedKeys[5] = {"1", "2", "3", "4", "5"};
constexpr std::string_view kHeldKeys[] = {"g", "left", "right", "+", "-"};

const char* helpOf(S screen, A action) {
  switch (action) {
    case A::Pause: return "pause";
    case A::Speed: return "speed";
    case A::Leave: return screen == S::Match ? "menu" : "quit";
    case A::Rematch: return "rematch";
    case A::Debug: return "debug";
    case A::SaveReplay: return "save a replay";
    case A::Sound: return "sound";
    case A::SeekBack: return "1 s back";
    case A::SeekForward: return "1 s on";
    case A::SeekStart: return "start";
    case A::Reenter: return "re-enter as red vs the AI";
    case A::PushSide: return "push sideways";
    case A::PushBehind: return "push from behind";
    case A::Restart: return "restart";
  }
  return "";
}

std::string upper(std::string_view key) {
  std::string s(key);
  if (s == "esc") return "Esc";
  if (s == "space" || s == "home") return std::string(1, char(s[0] - 'a' + 'A')) + s.substr(1);
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

std::optional<KeyBinding> bindingFor(KeyScreen screen, std::string_view key) {
  for (int i = 0; i < 5; ++i)
    if (key == kSpeedKeys[i]) return KeyBinding{key, A::Speed, i};
  for (const Row& r : kRows)
    if (r.screen == screen && r.binding.key == key) return r.binding;
  return std::nullopt;
}

const std::vector<std::string_view>& keyNames() {
  static const std::vector<std::string_view> names = [] {
    std::vector<std::string_view> n(std::begin(kSpeedKeys), std::end(kSpeedKeys));
    n.insert(n.end(), std::begin(kHeldKeys), std::end(kHeldKeys));
    for (const Row& r : kRows)
      if (std::find(n.begin(), n.end(), r.binding.key) == n.end()) n.push_back(r.binding.key);
    return n;
  }();
  return names;
}

bool isKeyName(std::string_view key) {
  const auto& n = keyNames();
  return std::find(n.begin(), n.end(), key) != n.end();
}

std::string keyHelp(KeyScreen screen) {
  std::string help;
  A last{};
  bool first = true;
  for (const Row& r : kRows) {
    if (r.screen != screen) continue;
    const bool sameAsLast = !first && r.binding.action == last;  // "P/Space pause"
    if (sameAsLast) {
      help += "/" + upper(r.binding.key);
    } else {
      if (!first) help += std::string(" ") + helpOf(screen, last) + ", ";
      help += upper(r.binding.key);
    }
    last = r.binding.action, first = false;
  }
  if (!first) help += std::string(" ") + helpOf(screen, last);
  help += ", 1-5 speed, arrows orbit, +/- zoom";
  if (screen == S::Match) help += ", G guard, wheel depth";
  return help;
}

}  // namespace sparring::client
