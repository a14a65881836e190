#include "game/client/hud.h"

#include <GLFW/glfw3.h>
#include <backends/imgui_impl_opengl3.h>

#include <algorithm>
#include <cfloat>
#include <cstdio>
#include <cmath>
#include <imgui.h>
#include <vector>

#include "game/client/renderer.h"

namespace sparring::client {

// The networked match's overlay: connection state, lobby, health and result.
namespace {

// A health bar: the health left in the boxer's colour over the damage just taken in pale gold.
void healthBar(double health, double trail, double full, ImU32 colour) {
  const ImVec2 size(260, 14);
  const ImVec2 p = ImGui::GetCursorScreenPos();
  ImDrawList* draw = ImGui::GetWindowDrawList();
  auto upTo = [&](double share) { return ImVec2(p.x + size.x * float(std::clamp(share, 0.0, 1.0)), p.y + size.y); };
  draw->AddRectFilled(p, ImVec2(p.x + size.x, p.y + size.y), IM_COL32(30, 30, 34, 220));
  draw->AddRectFilled(p, upTo(trail / full), IM_COL32(255, 214, 120, 255));
  draw->AddRectFilled(p, upTo(health / full), colour);
  draw->AddRect(p, ImVec2(p.x + size.x, p.y + size.y), IM_COL32(200, 200, 200, 160));
  ImGui::Dummy(size);
}

const ImU32 kRedBar = IM_COL32(220, 60, 60, 255), kBlueBar = IM_COL32(70, 110, 230, 255);

}  // namespace

void drawNetHud(const NetSession::View& v, NetSession& net, const MatchRules& rules, int fbw, const HitFeedback& hits) {
  const char* colour[2] = {"RED", "BLUE"};
  ImGui::SetNextWindowPos(ImVec2(10, 10));
  ImGui::Begin("Network", nullptr, ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoBackground);
  using S = NetPlayer::Status;
  switch (v.status) {
    case S::Idle:
    case S::Connecting:
    case S::Handshake: ImGui::Text("Connecting... (the log on the right says what is tried)"); break;
    case S::Reconnecting: ImGui::TextColored(ImVec4(1, 0.8f, 0.3f, 1), "Connection lost, reconnecting..."); break;
    case S::Refused: ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "Refused: %s", v.refusal.c_str()); break;
    case S::Disconnected:
      ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "%s", v.failure.empty() ? "Disconnected from the server." : v.failure.c_str());
      break;
    case S::Lobby:
    case S::Playing:
    case S::Spectating: {
      ImGui::Text("%s%s  -  you are %s", v.serverName.c_str(), net.hosting() ? "" : "",
                  v.slot < 0 ? "a spectator" : colour[v.slot]);
      if (net.hosting()) ImGui::TextDisabled("hosting on UDP port %u", unsigned(net.port()));
      for (int c = 0; c < 2; ++c) {
        const std::string who = v.lobby.occupied[c] ? v.lobby.names[c] : std::string("(waiting for a player)");
        ImGui::TextColored(c == 0 ? ImVec4(1, 0.4f, 0.4f, 1) : ImVec4(0.5f, 0.6f, 1, 1), "%s  %s%s%s", colour[c], who.c_str(),
                           v.lobby.occupied[c] && !v.lobby.connected[c] ? "  (reconnecting)" : "",
                           v.lobby.phase == net::Phase::Lobby && v.lobby.ready[c] ? "  ready" : "");
        if (v.lobby.phase != net::Phase::Lobby || v.shown.over)
          healthBar(v.shown.score.health[c], hits.trail(c), rules.health, c == 0 ? kRedBar : kBlueBar);
      }
      if (v.lobby.phase == net::Phase::Running) {
        ImGui::Text("Round %d/%d  %.0f s   RTT %.0f ms, input lead %d ticks", v.shown.score.round, rules.rounds,
                    v.shown.score.roundTimeLeft, v.roundTripMs, v.lead);
        if (v.correctionMm >= 0)
          ImGui::Text("snapshots lost %.1f%%, corrections %.0f mm (median, last second), smoothed %.0f mm now", 100 * v.snapshotLoss,
                      v.correctionMm, v.smoothingMm);
        else
          ImGui::Text("snapshots lost %.1f%%", 100 * v.snapshotLoss);
      }
      if (v.shown.over) ImGui::Text("%s", v.overText.c_str());
      if (v.slot >= 0 && v.lobby.phase == net::Phase::Lobby) {
        bool ready = v.lobby.ready[v.slot];
        if (ImGui::Checkbox(v.shown.over ? "Ready for a rematch" : "Ready", &ready)) net.setReady(ready);
      }
      break;
    }
  }
  ImGui::TextDisabled("Esc: leave");
  ImGui::End();
  if (!v.log.empty()) {
    ImGui::SetNextWindowPos(ImVec2(fbw - 10.0f, 10), ImGuiCond_Always, ImVec2(1, 0));
    ImGui::Begin("Log", nullptr, ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoBackground);
    for (const std::string& l : v.log) ImGui::TextDisabled("%s", l.c_str());
    ImGui::End();
  }
}

void drawPracticeHud(const PracticeSession& session, double difficulty, const BoxerCommand& cmd, const HitFeedback& hits) {
  const PracticeSession::View view = session.view();
  const Referee& match = view.referee;
  const MatchRules& rules = match.rules();
  ImGui::SetNextWindowPos(ImVec2(10, 10));
  ImGui::Begin("HUD", nullptr, ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoBackground);
  ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "RED (you)");
  healthBar(match.health(0), hits.trail(0), rules.health, kRedBar);
  ImGui::TextColored(ImVec4(0.5f, 0.6f, 1, 1), "BLUE (AI %.1f)", difficulty);
  healthBar(match.health(1), hits.trail(1), rules.health, kBlueBar);
  ImGui::Text("Round %d/%d  %.0f s   speed %.2fx%s%s", match.round(), rules.rounds, match.roundTimeLeft(),
              session.speed(), session.paused() ? "  PAUSED" : "",
              view.starved ? "  controller starved" : "");
  ImGui::Text("Command: %s", commandName(cmd.type));
  if (match.over())
    ImGui::Text("%s  (R: rematch)", match.winner() < 0 ? "Draw" : match.winner() == 0 ? "You win!" : "Blue wins");
  ImGui::End();
}

void drawTutorial(Tutorial& tutorial, int fbw) {
  ImGui::SetNextWindowPos(ImVec2(fbw - 10.0f, 10), ImGuiCond_Always, ImVec2(1, 0));
  ImGui::Begin("First minute", nullptr, ImGuiWindowFlags_AlwaysAutoResize);
  ImGui::Text("%s Hold the left mouse button and drag: your left hand follows", tutorial.moved ? "[x]" : "[ ]");
  ImGui::Text("%s Hold G to guard your head", tutorial.guarded ? "[x]" : "[ ]");
  ImGui::Text("%s Drag onto the blue boxer's head to punch (or flick up: jab)", tutorial.punched ? "[x]" : "[ ]");
  ImGui::TextDisabled("Wheel: target depth. Arrows, +/-: camera. 1-5: speed. F1: debug.");
  if (ImGui::Button("Got it")) tutorial.dismissed = true;
  ImGui::End();
}

void drawControllerPanel(PracticeSession& session) {
  ImGui::Begin("Controller (F1)");
  const auto h = session.history();
  std::vector<float> evals, cost, ms;
  for (const auto& r : h) evals.push_back(float(r.evaluations)), cost.push_back(float(r.bestCost)), ms.push_back(float(r.ms));
  if (!h.empty()) {
    ImGui::Text("evaluations/tick %d, best cost %.2f, %.1f ms/tick", h.back().evaluations, h.back().bestCost, h.back().ms);
    ImGui::Text("pose %.2f move %.2f guard %.2f punch %.2f effort %.2f", h.back().terms.pose, h.back().terms.move,
                h.back().terms.guard, h.back().terms.punch, h.back().terms.effort);
    ImGui::PlotLines("evaluations", evals.data(), int(evals.size()), 0, nullptr, 0, FLT_MAX, ImVec2(300, 50));
    ImGui::PlotLines("best cost", cost.data(), int(cost.size()), 0, nullptr, 0, FLT_MAX, ImVec2(300, 50));
    const char* termNames[5] = {"pose", "move", "guard", "punch", "effort"};
    for (int term = 0; term < 5; ++term) {
      std::vector<float> v;
      for (const auto& r : h) {
        const double t[5] = {r.terms.pose, r.terms.move, r.terms.guard, r.terms.punch, r.terms.effort};
        v.push_back(float(t[term]));
      }
      ImGui::PlotLines(termNames[term], v.data(), int(v.size()), 0, nullptr, 0, FLT_MAX, ImVec2(300, 30));
    }
    ImGui::Text("physics steps/s in rollouts: %.0f", h.back().ms > 0 ? 1000.0 * h.back().evaluations *
                session.ticksPerHorizon() * 2 / h.back().ms : 0.0);
    ImGui::PlotLines("ms/tick", ms.data(), int(ms.size()), 0, nullptr, 0, FLT_MAX, ImVec2(300, 50));
  }
  ControllerOptions s = session.humanSettings();
  bool changed = false;
  float w[4] = {float(s.costs.pose), float(s.costs.move), float(s.costs.punchDistance), float(s.costs.effort)};
  changed |= ImGui::SliderFloat("pose weight", &w[0], 0, 10);
  changed |= ImGui::SliderFloat("move weight", &w[1], 0, 1000);
  changed |= ImGui::SliderFloat("punch weight", &w[2], 0, 1000);
  changed |= ImGui::SliderFloat("effort weight", &w[3], 0, 5);
  int pop = s.population;
  changed |= ImGui::SliderInt("population", &pop, 4, 64);
  float sigma = float(s.sigma * 180 / M_PI);
  changed |= ImGui::SliderFloat("sigma (deg)", &sigma, 1, 40);
  float horizon = float(s.horizon);
  changed |= ImGui::SliderFloat("horizon (s)", &horizon, 0.3f, 1.2f);
  if (changed) {
    s.costs.pose = w[0], s.costs.move = w[1], s.costs.punchDistance = w[2], s.costs.effort = w[3];
    s.population = pop;
    s.sigma = sigma * M_PI / 180;
    s.horizon = horizon;
    session.setHumanSettings(s);
  }
  ImGui::End();
}

bool presentFrame(GLFWwindow* window, const std::string& screenshot, long frames, long& frame, int width, int height) {
  ImGui::Render();
  ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
  ++frame;
  bool written = true;
  if (!screenshot.empty() && frames > 0 && frame == frames && !writeScreenshot(screenshot, width, height)) {
    std::fprintf(stderr, "sparring: cannot write %s\n", screenshot.c_str());
    written = false;
  }
  glfwSwapBuffers(window);
  return written;
}

void drawLanList(LanBrowser& lan, uint16_t port, const std::function<void(const std::string& address, bool spectate)>& join) {
  ImGui::Separator();
  ImGui::TextUnformatted("Servers on this network");
  ImGui::SameLine();
  if (lan.searching()) ImGui::TextDisabled("searching...");
  else if (ImGui::SmallButton("Refresh")) lan.refresh(port);
  if (!lan.error().empty()) ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "%s", lan.error().c_str());
  else if (lan.searched() && lan.servers().empty()) ImGui::TextDisabled("none answered on UDP port %u", unsigned(port));
  for (size_t i = 0; i < lan.servers().size(); ++i) {
    const net::FoundServer& f = lan.servers()[i];
    ImGui::PushID(static_cast<int>(i));
    if (ImGui::SmallButton("Join")) join(f.address, false);
    ImGui::SameLine();
    if (ImGui::SmallButton("Watch")) join(f.address, true);
    ImGui::SameLine();
    ImGui::Text("%s  %s  %.0f ms", f.address.c_str(), net::statusSummary(f.status).c_str(), f.pingMs);
    ImGui::PopID();
  }
}

}  // namespace sparring::client
