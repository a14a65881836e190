#pragma once
// The client's Dear ImGui overlays: the networked match's status and lobby, the
// practice match's health bars, the first-minute hints and the controller's debug
// panel (F1). Called between ImGui::NewFrame() and ImGui::Render().
#include <functional>
#include <string>

#include "game/client/practice_session.h"
#include "game/client/hit_feedback.h"
#include "game/client/lan_browser.h"
#include "game/client/net_session.h"

struct GLFWwindow;

namespace sparring::client {

struct Tutorial {
  bool moved = false, guarded = false, punched = false, dismissed = false;
  bool done() const { return moved && guarded && punched; }
};

// Health bars show, behind the health left, the damage just taken (HitFeedback's trail).
void drawNetHud(const NetSession::View& v, NetSession& net, const MatchRules& rules, int fbw, const HitFeedback& hits);
void drawPracticeHud(const PracticeSession& session, double difficulty, const BoxerCommand& cmd, const HitFeedback& hits);
void drawTutorial(Tutorial& tutorial, int fbw);
// The start menu's list of servers on the local network (port `port`), a Join and a
// Watch button per server, and Refresh.
void drawLanList(LanBrowser& lan, uint16_t port, const std::function<void(const std::string& address, bool spectate)>& join);
// Plots of the human's controller and sliders that tune it live.
void drawControllerPanel(PracticeSession& session);

// The end of every frame (after ImGui::NewFrame and the overlays): ImGui's draw data
// onto the picture, the frame counted, on the last of `frames` the screenshot written,
// the buffers swapped. False if the screenshot could not be written.
bool presentFrame(GLFWwindow* window, const std::string& screenshot, long frames, long& frame, int width, int height);

}  // namespace sparring::client
