#include "game/client/cycle_viewer.h"

#include <GLFW/glfw3.h>
#include <imgui.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>

#include <cmath>
#include <cstdio>
#include <stb_image_write.h>
#include <vector>

#include "controllers/locomotion/gait_run.h"
#include "engine/asset_error.h"
#include "game/client/cycle_playback.h"
#include "game/client/follow_view.h"
#include "game/client/hud.h"
#include "game/client/renderer.h"

namespace sparring::client {

int runCycleViewer(GLFWwindow* window, const ViewerOptions& o) {
  Cycle cycle;
  SceneDef scene;
  try {
    cycle = loadCycle(o.file);
    scene = loadGaitScene(o.assets, cycle.character);
    World check(scene);
    checkCycleFits(cycle, check, 0, o.file);
  } catch (const AssetError& e) {
    std::fprintf(stderr, "sparring: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sparring: cannot show %s: %s\n", o.file.c_str(), e.what());
    return 2;
  }
  const int rootBody = scene.characters[0].def.rootBone;
  CyclePlayback playback(std::move(cycle));
  Renderer renderer(scene, Renderer::Stage::Ground);
  FollowCamera camera;
  auto drawAt = [&](int fbw, int fbh) {
    camera.begin(renderer, playback.rootPosition(rootBody), fbw, fbh);
    renderer.drawScene(playback.previous(), playback.current(), playback.alpha());
  };
  if (!o.strip.empty()) {
    // Six snapshots of one pass, the middle third of each view, side by side, a little closer.
    camera.distance = 3.2;
    int fbw = 0, fbh = 0;
    glfwGetFramebufferSize(window, &fbw, &fbh);
    const int shots = 6, crop = fbw / 3, n = static_cast<int>(playback.cycle().frames.size());
    std::vector<unsigned char> strip(size_t(crop) * shots * fbh * 3), view(size_t(fbw) * fbh * 3);
    for (int k = 0; k < shots; ++k) {
      playback.seekFrame(static_cast<double>(k) * n / shots);
      drawAt(fbw, fbh);
      glFinish();
      glPixelStorei(GL_PACK_ALIGNMENT, 1);
      glReadPixels(0, 0, fbw, fbh, GL_RGB, GL_UNSIGNED_BYTE, view.data());
      for (int y = 0; y < fbh; ++y)
        std::copy_n(view.data() + (size_t(y) * fbw + crop) * 3, size_t(crop) * 3,
                    strip.data() + (size_t(y) * crop * shots + size_t(k) * crop) * 3);
    }
    stbi_flip_vertically_on_write(1);
    if (!stbi_write_png(o.strip.c_str(), crop * shots, fbh, 3, strip.data(), crop * shots * 3)) {
      std::fprintf(stderr, "sparring: cannot write %s\n", o.strip.c_str());
      return 1;
    }
    std::printf("sparring: wrote %s (%d snapshots across the %d-frame cycle)\n", o.strip.c_str(), shots, n);
    return 0;
  }
  long frame = 0;
  int exitCode = 0;
  FrameClock clock(o.frameTime);
  KeyEdges keys;
  while (!glfwWindowShouldClose(window) && (o.frames == 0 || frame < o.frames)) {
    glfwPollEvents();
    int fbw = 0, fbh = 0;
    glfwGetFramebufferSize(window, &fbw, &fbh);
    handlePlaybackKeys(window, keys, playback);
    if (keys.pressed(window, GLFW_KEY_ESCAPE)) break;
    camera.handleKeys(window);
    playback.advance(clock.next());

    drawAt(fbw, fbh);

    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    ImGui::SetNextWindowPos(ImVec2(10, 10), ImGuiCond_Always);
    ImGui::Begin("cycle", nullptr, ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoTitleBar);
    const Cycle& c = playback.cycle();
    ImGui::Text("%s: gait cycle of %zu frames (%.2f s), stride %.2f m", c.character.c_str(), c.frames.size(),
                c.frames.size() / c.rateHz, playback.stride().norm());
    ImGui::Text("frame %d  pass %ld  speed %.2fx%s", playback.frame(), playback.pass(), playback.speed(),
                playback.paused() ? "  PAUSED" : "");
    ImGui::TextDisabled("P/space pause, 1-5 speed, left/right orbit, +/- zoom, Esc quit");
    ImGui::End();
    if (!presentFrame(window, o.screenshot, o.frames, frame, fbw, fbh)) exitCode = 1;
  }
  return exitCode;
}

}  // namespace sparring::client
