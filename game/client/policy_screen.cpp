// `sparring --view policy.json`: the trained policy acting in its env, a follow camera,
// F / G push the character from the side / from behind, R a new episode; the HUD traces
// the forward speed of the last ten seconds.
#include <imgui.h>

#include "engine/asset_error.h"
#include "game/client/follow_view.h"
#include "game/client/policy_playback.h"
#include "game/client/screens.h"

namespace sparring::client {

namespace {

constexpr double kPushSpeed = 0.6;  // m/s given to the whole character by one key press

std::unique_ptr<PolicyPlayback> openPolicy(const std::string& file, const std::string& assets) {
  try {
    return std::make_unique<PolicyPlayback>(file, assets);
  } catch (const AssetError& e) {
    throw ScreenError(e.what());
  } catch (const std::exception& e) {
    throw ScreenError("cannot play " + file + ": " + e.what());
  }
}

class PolicyScreen : public Screen {
 public:
  PolicyScreen(const std::string& file, const std::string& assets, Navigator& nav)
      : nav_(nav), playback_(openPolicy(file, assets)), renderer_(playback_->scene(), Renderer::Stage::Ground) {}

  void update(const FrameInput& in) override {
    PolicyPlayback& p = *playback_;
    for (const std::string& key : in.keys) {
      const auto b = bindingFor(KeyScreen::Policy, key);
      if (!b) continue;
      switch (b->action) {
        case KeyAction::Pause: p.setPaused(!p.paused()); break;
        case KeyAction::Speed: p.setSpeed(kViewSpeeds[b->speed]); break;
        case KeyAction::PushSide: p.push(Eigen::Vector3d(0, kPushSpeed, 0)); break;
        case KeyAction::PushBehind: p.push(Eigen::Vector3d(kPushSpeed, 0, 0)); break;
        case KeyAction::Restart: p.restart(); break;
        case KeyAction::Leave: nav_.quit(); break;
        default: break;
      }
    }
    camera_.steer(in.held);
    p.advance(in.seconds);
  }

  void draw(const FrameView& v) override {
    PolicyPlayback& p = *playback_;
    camera_.begin(renderer_, p.rootPosition(), v.width, v.height);
    renderer_.drawScene(p.previous(), p.current(), p.alpha());

    ImGui::SetNextWindowPos(ImVec2(10, 10), ImGuiCond_Always);
    ImGui::Begin("policy", nullptr, ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoTitleBar);
    ImGui::Text("%s %s: episode %ld, %.1f s, %s", p.envName().c_str(), p.label().c_str(), p.episode() + 1, p.episodeSeconds(),
                p.ended() ? "ENDED" : p.fallen() ? "FALLEN" : "up");
    if (p.replay()) ImGui::Text("return %.3f of the run's %.3f", p.episodeReturn(), p.recordedReturn());
    ImGui::Text("speed %.2f m/s, mean %.2f m/s   falls %d  pushes %d   %.2fx%s", p.forwardSpeed(), p.meanSpeed(),
                p.falls(), p.pushes(), p.speed(), p.paused() ? "  PAUSED" : "");
    const auto& trace = p.speedTrace();
    ImGui::PlotLines("##speed", trace.data(), static_cast<int>(trace.size()), 0, "forward speed, last 10 s (-0.5..2 m/s)",
                     -0.5f, 2.0f, ImVec2(360, 80));
    ImGui::TextDisabled("%s", keyHelp(KeyScreen::Policy).c_str());
    ImGui::End();
  }

 private:
  Navigator& nav_;
  std::unique_ptr<PolicyPlayback> playback_;
  Renderer renderer_;
  FollowCamera camera_;
};

}  // namespace

std::unique_ptr<Screen> makePolicyScreen(const std::string& file, const std::string& assets, Navigator& nav) {
  return std::make_unique<PolicyScreen>(file, assets, nav);
}

}  // namespace sparring::client
