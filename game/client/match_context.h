#pragma once
// What the match screens (menu, practice, networked and watched match) share: the ring's
// renderer, the practice match (it plays behind the menu and waits while a networked
// match runs), the camera, the hit effects and sounds, the LAN list, the toast line and
// the frames where punches landed (the report's hit_frames).
#include <glm/glm.hpp>
#include <string>
#include <vector>

#include "game/client/client_options.h"
#include "game/client/frame_input.h"
#include "game/client/hit_feedback.h"
#include "game/client/hud.h"
#include "game/client/lan_browser.h"
#include "game/client/pointer_commands.h"
#include "game/client/practice_session.h"
#include "game/client/renderer.h"
#include "game/client/sound.h"
#include "net/join_password.h"

namespace sparring::client {

// Behind and above the human's boxer, orbiting about the ring's centre.
struct MatchCamera {
  double yaw = 0.45, distance = 2.3;
  double depth = 0.45;  // the pointer's target plane, m in front of the boxer (the wheel moves it)
  glm::mat4 view(int self) const;
  glm::mat4 projection(const FrameView& v) const;
  void steer(const FrameInput& in);
};

class MatchContext {
 public:
  MatchContext(const Content& content, const ClientOptions& options);

  const Content& content;
  const ClientOptions& options;
  Renderer renderer;
  PracticeSession practice;
  HitFeedback hits;
  Sound sound;
  LanBrowser lan;
  Tutorial tutorial;
  MatchCamera camera;
  double difficulty;
  bool showDebug = false;
  std::vector<long> hitFrames;
  // The menu's fields, kept while a match it started runs or fails.
  char address[64] = "127.0.0.1:27960";
  char password[net::kMaxPasswordBytes + 1] = "";  // every password a file may hold fits

  // What every match screen does with its input: M sound, F1 debug, the camera.
  void handleSharedInput(const FrameInput& in);
  // The pointer as PointerCommands reads it, seen from behind boxer `self`.
  PointerFrame pointerFrame(const FrameInput& in, int self) const;
  void toast(const std::string& text, double seconds, double now);
  // A session's picture: its new hits start their effects and sounds, the bell rings at
  // a round's start and the match's end, the scene is drawn shaken by the last hit, and,
  // given the human's command, its hand's path and target.
  void drawMatch(const SessionView& shown, const FrameView& view, const BoxerCommand* command = nullptr);
  void drawToast(const FrameView& view) const;

 private:
  std::string toast_;
  double toastUntil_ = 0;
  int bellRound_ = 0;
  bool bellOver_ = false;
};

}  // namespace sparring::client
