#include <GLFW/glfw3.h>
#include <imgui.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>

#include <cstdio>
#include <memory>

#include "engine/asset_error.h"
#include "game/client/cycle_viewer.h"
#include "game/client/follow_view.h"
#include "game/client/hud.h"
#include "game/client/policy_playback.h"
#include "game/client/renderer.h"

namespace sparring::client {

namespace {
constexpr double kPushSpeed = 0.6;  // m/s given to the whole character by one key press
}

int runPolicyViewer(GLFWwindow* window, const ViewerOptions& o) {
  if (!o.strip.empty()) {
    std::fprintf(stderr, "sparring: --strip is for a gait cycle; %s is a policy file\n", o.file.c_str());
    return 2;
  }
  std::unique_ptr<PolicyPlayback> playback;
  try {
    playback = std::make_unique<PolicyPlayback>(o.file, o.assets);
  } catch (const AssetError& e) {
    std::fprintf(stderr, "sparring: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sparring: cannot play %s: %s\n", o.file.c_str(), e.what());
    return 2;
  }
  PolicyPlayback& p = *playback;
  Renderer renderer(p.scene(), Renderer::Stage::Ground);
  FollowCamera camera;
  KeyEdges keys;
  long frame = 0;
  int exitCode = 0;
  FrameClock clock(o.frameTime);
  while (!glfwWindowShouldClose(window) && (o.frames == 0 || frame < o.frames)) {
    glfwPollEvents();
    int fbw = 0, fbh = 0;
    glfwGetFramebufferSize(window, &fbw, &fbh);
    handlePlaybackKeys(window, keys, p);
    if (keys.pressed(window, GLFW_KEY_F)) p.push(Eigen::Vector3d(0, kPushSpeed, 0));
    if (keys.pressed(window, GLFW_KEY_G)) p.push(Eigen::Vector3d(kPushSpeed, 0, 0));
    if (keys.pressed(window, GLFW_KEY_R)) p.restart();
    if (keys.pressed(window, GLFW_KEY_ESCAPE)) break;
    camera.handleKeys(window);
    p.advance(clock.next());

    camera.begin(renderer, p.rootPosition(), fbw, fbh);
    renderer.drawScene(p.previous(), p.current(), p.alpha());

    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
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
    ImGui::TextDisabled("F push sideways, G push from behind, R restart, P pause, 1-5 speed, arrows orbit, +/- zoom");
    ImGui::End();
    if (!presentFrame(window, o.screenshot, o.frames, frame, fbw, fbh)) exitCode = 1;
  }
  return exitCode;
}

}  // namespace sparring::client
