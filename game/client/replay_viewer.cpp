// `sparring --replay FILE`: a recorded match in 3D. P or space pause, 1-5 speed (0.12x
// to 2x), , and . seek a second back and forth, Home to the start, the slider to any
// tick, arrows orbit, +/- zoom; E re-enters: the match continues from this frame as a
// practice match, you as red against the AI.
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>

#include <cstdio>
#include <memory>

#include "game/client/cycle_viewer.h"
#include "game/client/follow_view.h"
#include "game/client/hud.h"
#include "game/client/replay_playback.h"
#include "game/client/renderer.h"

namespace sparring::client {

int runReplayViewer(GLFWwindow* window, const ViewerOptions& o, const Content& content, std::optional<ReplayReentry>* reenter) {
  std::unique_ptr<ReplayPlayback> playback;
  try {
    playback = std::make_unique<ReplayPlayback>(o.file, content);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sparring: cannot play the replay: %s\n", e.what());
    return 2;
  }
  ReplayPlayback& p = *playback;
  Renderer renderer(content.scene);
  FollowCamera camera;
  camera.yaw = -1.57, camera.distance = 3.2;  // from the side of the ring, both boxers in view
  KeyEdges keys;
  long frame = 0;
  int exitCode = 0;
  FrameClock clock(o.frameTime);
  const auto secondsOfTicks = [&](double s) { return static_cast<long>(s / p.tickSeconds()); };
  if (o.reenterAt >= 0 && reenter) {
    p.seek(static_cast<uint32_t>(o.reenterAt));
    *reenter = ReplayReentry{p.current(), p.score()};
    std::fprintf(stderr, "sparring: re-entering the replay at tick %u of %u\n", p.tick(), p.ticks());
    return 0;
  }
  while (!glfwWindowShouldClose(window) && (o.frames == 0 || frame < o.frames)) {
    glfwPollEvents();
    int fbw = 0, fbh = 0;
    glfwGetFramebufferSize(window, &fbw, &fbh);
    handlePlaybackKeys(window, keys, p);
    if (keys.pressed(window, GLFW_KEY_COMMA)) p.seek(static_cast<uint32_t>(std::max(0L, static_cast<long>(p.tick()) - secondsOfTicks(1))));
    if (keys.pressed(window, GLFW_KEY_PERIOD)) p.seek(p.tick() + static_cast<uint32_t>(secondsOfTicks(1)));
    if (keys.pressed(window, GLFW_KEY_HOME)) p.seek(0);
    if (keys.pressed(window, GLFW_KEY_E) && reenter) {
      *reenter = ReplayReentry{p.current(), p.score()};
      break;
    }
    if (keys.pressed(window, GLFW_KEY_ESCAPE)) break;
    camera.handleKeys(window);
    p.advance(clock.next());

    const WorldState& a = p.previous();
    const WorldState& b = p.current();
    const int roots[2] = {content.scene.characters[0].def.rootBone, content.scene.characters[1].def.rootBone};
    const size_t blueFirst = content.scene.characters[0].def.bones.size();
    Eigen::Vector3d mid = Eigen::Vector3d::Zero();
    for (int c = 0; c < 2; ++c) {
      const auto& pos = b.bodies[static_cast<size_t>(roots[c]) + (c ? blueFirst : 0)].position;
      mid += 0.5 * Eigen::Vector3d(pos[0], pos[1], pos[2]);
    }
    camera.begin(renderer, mid, fbw, fbh);
    renderer.drawScene(a, b, p.alpha());

    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    ImGui::SetNextWindowPos(ImVec2(10, 10), ImGuiCond_Always);
    ImGui::Begin("replay", nullptr, ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoTitleBar);
    const Match& m = p.match();
    ImGui::Text("replay: %s, round %d, %.1f s left   %.2fx%s%s", p.replay().quantized ? "hosted match" : "practice", m.round(),
                m.roundTimeLeft(), p.speed(), p.paused() ? "  PAUSED" : "", p.atEnd() ? "  END" : "");
    ImGui::Text("red %.0f  |  blue %.0f   punches %d : %d%s", m.health(0), m.health(1), m.punchesLanded(0), m.punchesLanded(1),
                p.faithful() ? "" : "   (differs from the recording!)");
    int tick = static_cast<int>(p.tick());
    ImGui::SetNextItemWidth(420);
    if (ImGui::SliderInt("##tick", &tick, 0, static_cast<int>(p.ticks()), "tick %d")) p.seek(static_cast<uint32_t>(tick));
    ImGui::TextDisabled("P pause, 1-5 speed, , . seek 1 s, Home start, E re-enter as red vs the AI, arrows orbit, +/- zoom");
    ImGui::End();
    if (!presentFrame(window, o.screenshot, o.frames, frame, fbw, fbh)) exitCode = 1;
  }
  return exitCode;
}

}  // namespace sparring::client
