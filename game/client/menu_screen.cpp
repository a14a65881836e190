// The start menu, over the practice match: the AI's difficulty, practice, host, join or
// watch at an address (with a password for private matches), and the servers found on
// the local network.
#include <imgui.h>

#include "game/client/screens.h"

namespace sparring::client {

namespace {

class MenuScreen : public Screen {
 public:
  MenuScreen(MatchContext& m, Navigator& nav, const std::string& problem) : m_(m), nav_(nav), problem_(problem) {}

  void update(const FrameInput& in) override {
    m_.handleSharedInput(in);
    m_.lan.poll();
    if (!m_.lan.searched() && !m_.lan.searching()) m_.lan.refresh(m_.options.net.port);
  }

  void draw(const FrameView& v) override {
    m_.drawMatch(m_.practice.sessionView(), v);
    ImGui::SetNextWindowPos(ImVec2(v.width * 0.5f, v.height * 0.5f), ImGuiCond_Always, ImVec2(0.5f, 0.5f));
    ImGui::Begin("Sparring", nullptr, ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoCollapse);
    ImGui::TextUnformatted("Physics boxing: your boxer is steered by an optimizer, not animations.");
    float d = float(m_.difficulty);
    if (ImGui::SliderFloat("AI difficulty", &d, 0, 1)) m_.difficulty = d;
    if (ImGui::Button("Practice vs AI", ImVec2(240, 0))) nav_.playPractice();
    ImGui::Separator();
    if (ImGui::Button("Host a match", ImVec2(240, 0))) play(true, "", false);
    ImGui::SameLine();
    ImGui::TextDisabled("UDP port %u, speed %.2fx", unsigned(m_.options.net.port), m_.practice.speed());
    ImGui::InputText("address:port", m_.address, sizeof m_.address);
    ImGui::InputText("password (private matches)", m_.password, sizeof m_.password, ImGuiInputTextFlags_Password);
    if (ImGui::Button("Join", ImVec2(240, 0))) play(false, m_.address, false);
    ImGui::SameLine();
    if (ImGui::Button("Watch", ImVec2(120, 0))) play(false, m_.address, true);
    drawLanList(m_.lan, m_.options.net.port, [&](const std::string& where, bool watch) { play(false, where, watch); });
    if (!problem_.empty()) ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "%s", problem_.c_str());
    ImGui::End();
    m_.drawToast(v);
  }

  uint32_t ticksPlayed() const override { return static_cast<uint32_t>(m_.practice.ticks()); }

 private:
  void play(bool host, const std::string& address, bool watch) {
    NetSessionOptions p = m_.options.net;
    p.host = host, p.address = address, p.spectate = watch;
    p.speed = m_.practice.speed();
    p.player.password = m_.password;
    nav_.playNetwork(p);
  }

  MatchContext& m_;
  Navigator& nav_;
  std::string problem_;
};

}  // namespace

std::unique_ptr<Screen> makeMenuScreen(MatchContext& match, Navigator& nav, const std::string& problem) {
  return std::make_unique<MenuScreen>(match, nav, problem);
}

}  // namespace sparring::client
