// `sparring --replay FILE`: a recorded match in 3D. P or space pause, 1-5 speed (0.12x
// to 2x), , and . seek a second back and forth, Home to the start, the slider to any
// tick, arrows orbit, +/- zoom; E re-enters: the match continues from this frame as a
// practice match, you as red against the AI.
#include <imgui.h>

#include <cstdio>

#include "game/client/follow_view.h"
#include "game/client/screens.h"

namespace sparring::client {

namespace {

class ReplayScreen : public Screen {
 public:
  ReplayScreen(const std::string& file, const Content& content, Navigator& nav, long reenterAt)
      : content_(content), nav_(nav), playback_(open(file, content)), renderer_(content.scene) {
    camera_.yaw = -1.57, camera_.distance = 3.2;  // from the side of the ring, both boxers in view
    if (reenterAt >= 0) {
      playback_.seek(static_cast<uint32_t>(reenterAt));
      std::fprintf(stderr, "sparring: re-entering the replay at tick %u of %u\n", playback_.tick(), playback_.ticks());
      nav_.playPractice(playback_.reentry());
    }
  }

  void update(const FrameInput& in) override {
    ReplayPlayback& p = playback_;
    const auto ticksOf = [&](double s) { return static_cast<long>(s / p.tickSeconds()); };
    for (const std::string& key : in.keys) {
      const auto b = bindingFor(KeyScreen::Replay, key);
      if (!b) continue;
      switch (b->action) {
        case KeyAction::Pause: p.setPaused(!p.paused()); break;
        case KeyAction::Speed: p.setSpeed(kViewSpeeds[b->speed]); break;
        case KeyAction::SeekBack: p.seek(static_cast<uint32_t>(std::max(0L, static_cast<long>(p.tick()) - ticksOf(1)))); break;
        case KeyAction::SeekForward: p.seek(p.tick() + static_cast<uint32_t>(ticksOf(1))); break;
        case KeyAction::SeekStart: p.seek(0); break;
        case KeyAction::Reenter: nav_.playPractice(p.reentry()); break;
        case KeyAction::Leave: nav_.quit(); break;
        default: break;
      }
    }
    camera_.steer(in.held);
    p.advance(in.seconds);
  }

  void draw(const FrameView& v) override {
    ReplayPlayback& p = playback_;
    const WorldState& b = p.current();
    const int roots[2] = {content_.scene.characters[0].def.rootBone, content_.scene.characters[1].def.rootBone};
    const size_t blueFirst = content_.scene.characters[0].def.bones.size();
    Eigen::Vector3d mid = Eigen::Vector3d::Zero();
    for (int c = 0; c < 2; ++c) {
      const auto& pos = b.bodies[static_cast<size_t>(roots[c]) + (c ? blueFirst : 0)].position;
      mid += 0.5 * Eigen::Vector3d(pos[0], pos[1], pos[2]);
    }
    camera_.begin(renderer_, mid, v.width, v.height);
    renderer_.drawScene(p.previous(), b, p.alpha());

    ImGui::SetNextWindowPos(ImVec2(10, 10), ImGuiCond_Always);
    ImGui::Begin("replay", nullptr, ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoTitleBar);
    const Referee& m = p.referee();
    ImGui::Text("replay: %s, round %d, %.1f s left   %.2fx%s%s", p.replay().quantized ? "hosted match" : "practice", m.round(),
                m.roundTimeLeft(), p.speed(), p.paused() ? "  PAUSED" : "", p.atEnd() ? "  END" : "");
    ImGui::Text("red %.0f  |  blue %.0f   punches %d : %d%s", m.health(0), m.health(1), m.punchesLanded(0), m.punchesLanded(1),
                p.faithful() ? "" : "   (differs from the recording!)");
    int tick = static_cast<int>(p.tick());
    ImGui::SetNextItemWidth(420);
    if (ImGui::SliderInt("##tick", &tick, 0, static_cast<int>(p.ticks()), "tick %d")) p.seek(static_cast<uint32_t>(tick));
    ImGui::TextDisabled("%s", keyHelp(KeyScreen::Replay).c_str());
    ImGui::End();
  }

  uint32_t ticksPlayed() const override { return playback_.tick(); }

 private:
  static ReplayPlayback open(const std::string& file, const Content& content) {
    try {
      return ReplayPlayback(file, content);
    } catch (const std::exception& e) {
      throw ScreenError(std::string("cannot play the replay: ") + e.what());
    }
  }

  const Content& content_;
  Navigator& nav_;
  ReplayPlayback playback_;
  Renderer renderer_;
  FollowCamera camera_;
};

}  // namespace

std::unique_ptr<Screen> makeReplayScreen(const std::string& file, const Content& content, Navigator& nav, long reenterAt) {
  return std::make_unique<ReplayScreen>(file, content, nav, reenterAt);
}

}  // namespace sparring::client
