// `sparring --view cycle.json`: the gait cycle in 3D with a follow camera; --strip writes
// 6 snapshots across one cycle side by side (for docs and notes).
#include <imgui.h>

#include <cstdio>
#include <stb_image_write.h>
#include <vector>

#include "controllers/locomotion/gait_run.h"
#include "engine/asset_error.h"
#include "game/client/cycle_playback.h"
#include "game/client/follow_view.h"
#include "game/client/gl.h"
#include "game/client/screens.h"

namespace sparring::client {

namespace {

// A cycle and its character's scene, checked to fit each other.
struct CycleFile {
  Cycle cycle;
  SceneDef scene;
};

CycleFile openCycle(const std::string& file, const std::string& assets) {
  try {
    CycleFile f{loadCycle(file), {}};
    f.scene = loadGaitScene(assets, f.cycle.character);
    World check(f.scene);
    checkCycleFits(f.cycle, check, 0, file);
    return f;
  } catch (const AssetError& e) {
    throw ScreenError(e.what());
  } catch (const std::exception& e) {
    throw ScreenError("cannot show " + file + ": " + e.what());
  }
}

class CycleScreen : public Screen {
 public:
  explicit CycleScreen(CycleFile file, Navigator* nav = nullptr)
      : nav_(nav),
        rootBody_(file.scene.characters[0].def.rootBone),
        playback_(std::move(file.cycle)),
        renderer_(file.scene, Renderer::Stage::Ground) {}

  void update(const FrameInput& in) override {
    for (const std::string& key : in.keys) {
      const auto b = bindingFor(KeyScreen::Cycle, key);
      if (!b) continue;
      if (b->action == KeyAction::Pause) playback_.setPaused(!playback_.paused());
      if (b->action == KeyAction::Speed) playback_.setSpeed(kViewSpeeds[b->speed]);
      if (b->action == KeyAction::Leave && nav_) nav_->quit();
    }
    camera_.steer(in.held);
    playback_.advance(in.seconds);
  }

  void draw(const FrameView& v) override {
    drawScene(v.width, v.height);
    ImGui::SetNextWindowPos(ImVec2(10, 10), ImGuiCond_Always);
    ImGui::Begin("cycle", nullptr, ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoTitleBar);
    const Cycle& c = playback_.cycle();
    ImGui::Text("%s: gait cycle of %zu frames (%.2f s), stride %.2f m", c.character.c_str(), c.frames.size(),
                c.frames.size() / c.rateHz, playback_.stride().norm());
    ImGui::Text("frame %d  pass %ld  speed %.2fx%s", playback_.frame(), playback_.pass(), playback_.speed(),
                playback_.paused() ? "  PAUSED" : "");
    ImGui::TextDisabled("%s", keyHelp(KeyScreen::Cycle).c_str());
    ImGui::End();
  }

  // Six snapshots of one pass, the middle third of each view, side by side, a little closer.
  int writeStrip(const std::string& png, int width, int height) {
    camera_.distance = 3.2;
    const int shots = 6, crop = width / 3, n = static_cast<int>(playback_.cycle().frames.size());
    std::vector<unsigned char> strip(size_t(crop) * shots * height * 3), view(size_t(width) * height * 3);
    for (int k = 0; k < shots; ++k) {
      playback_.seekFrame(static_cast<double>(k) * n / shots);
      drawScene(width, height);
      glFinish();
      glPixelStorei(GL_PACK_ALIGNMENT, 1);
      glReadPixels(0, 0, width, height, GL_RGB, GL_UNSIGNED_BYTE, view.data());
      for (int y = 0; y < height; ++y)
        std::copy_n(view.data() + (size_t(y) * width + crop) * 3, size_t(crop) * 3,
                    strip.data() + (size_t(y) * crop * shots + size_t(k) * crop) * 3);
    }
    stbi_flip_vertically_on_write(1);
    if (!stbi_write_png(png.c_str(), crop * shots, height, 3, strip.data(), crop * shots * 3)) {
      std::fprintf(stderr, "sparring: cannot write %s\n", png.c_str());
      return 1;
    }
    std::printf("sparring: wrote %s (%d snapshots across the %d-frame cycle)\n", png.c_str(), shots, n);
    return 0;
  }

 private:
  void drawScene(int width, int height) {
    camera_.begin(renderer_, playback_.rootPosition(rootBody_), width, height);
    renderer_.drawScene(playback_.previous(), playback_.current(), playback_.alpha());
  }

  Navigator* nav_;
  int rootBody_;
  CyclePlayback playback_;
  Renderer renderer_;
  FollowCamera camera_;
};

}  // namespace

std::unique_ptr<Screen> makeCycleScreen(const std::string& file, const std::string& assets, Navigator& nav) {
  return std::make_unique<CycleScreen>(openCycle(file, assets), &nav);
}

int writeCycleStrip(const std::string& file, const std::string& assets, const std::string& png, int width, int height) {
  return CycleScreen(openCycle(file, assets)).writeStrip(png, width, height);
}

}  // namespace sparring::client
