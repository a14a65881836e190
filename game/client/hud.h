#pragma once
// The client's Dear ImGui overlays: the networked match's status and lobby, the
// practice match's health bars, the first-minute hints and the controller's debug
// panel (F1). Called between ImGui::NewFrame() and ImGui::Render().
#include "game/client/game_session.h"
#include "game/client/net_session.h"

namespace sparring::client {

struct Tutorial {
  bool moved = false, guarded = false, punched = false, dismissed = false;
  bool done() const { return moved && guarded && punched; }
};

void drawNetHud(const NetSession::View& v, NetSession& net, const MatchRules& rules, int fbw);
void drawPracticeHud(const GameSession& session, double difficulty, const BoxerCommand& cmd);
void drawTutorial(Tutorial& tutorial, int fbw);
// Plots of the human's controller and sliders that tune it live.
void drawControllerPanel(GameSession& session);

}  // namespace sparring::client
