// sparring: the game client. A practice match against the AI with click-and-drag
// control (left mouse: left hand, right mouse: right hand; drag onto the opponent to
// punch there), after Dear ImGui's example_glfw_opengl3 main loop.
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <stb_image_write.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <glm/gtc/matrix_transform.hpp>
#include <nlohmann/json.hpp>

#include "controllers/boxer_settings.h"
#include "engine/asset_error.h"
#include "game/client/game_session.h"
#include "game/client/gl.h"
#include "game/client/input_script.h"
#include "game/client/picking.h"
#include "game/client/renderer.h"
#include "game/stats.h"

using namespace sparring;
using namespace sparring::client;

namespace {

struct Options {
  double speed = 0.5, difficulty = 0.5, frameTime = 0;
  int width = 1280, height = 720, threads = 2;
  long frames = 0;
  std::string script, screenshot, report;
  bool practice = false, noSave = false;
};

std::filesystem::path configFile() {
  const char* xdg = std::getenv("XDG_CONFIG_HOME");
  const char* home = std::getenv("HOME");
  std::filesystem::path dir = xdg && *xdg ? xdg : (home ? std::filesystem::path(home) / ".config" : ".");
  return dir / "sparring" / "client.json";
}

// Persisted settings: read before the flags (which override), written on exit.
void loadConfig(Options& o) {
  std::ifstream in(configFile());
  if (!in) return;
  try {
    auto j = nlohmann::json::parse(in);
    o.speed = j.value("speed", o.speed);
    o.difficulty = j.value("difficulty", o.difficulty);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sparring: ignoring %s: %s\n", configFile().c_str(), e.what());
  }
}

void saveConfig(const Options& o, double speed, double difficulty) {
  if (o.noSave) return;
  std::error_code ec;
  std::filesystem::create_directories(configFile().parent_path(), ec);
  std::ofstream out(configFile());
  if (out) out << nlohmann::json{{"speed", speed}, {"difficulty", difficulty}}.dump(2) << "\n";
}

bool writeScreenshot(const std::string& path, int w, int h) {
  std::vector<unsigned char> pixels(size_t(w) * h * 3);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, w, h, GL_RGB, GL_UNSIGNED_BYTE, pixels.data());
  stbi_flip_vertically_on_write(1);
  return stbi_write_png(path.c_str(), w, h, 3, pixels.data(), w * 3) != 0;
}

struct Pointer {
  bool down[2] = {false, false};
  double x = 0, y = 0;
  double pressX[2] = {0, 0}, pressY[2] = {0, 0}, pressTime[2] = {0, 0};
};

struct Tutorial {
  bool moved = false, guarded = false, punched = false, dismissed = false;
  bool done() const { return moved && guarded && punched; }
};

}  // namespace

int main(int argc, char** argv) {
  Options o;
  loadConfig(o);
  CLI::App app{"sparring: physics boxing against the AI. Left mouse drags the left hand, right mouse the right "
               "hand; drag onto the opponent to punch there. G guard, P pause, R rematch, 1-5 speed, F1 debug."};
  app.add_option("--speed", o.speed, "Game speed (0.12, 0.16, 0.2, 0.5, 1.0)")->check(CLI::Range(0.05, 2.0));
  app.add_option("--difficulty", o.difficulty, "AI difficulty, 0 to 1")->check(CLI::Range(0.0, 1.0));
  app.add_option("--threads", o.threads, "Rollout threads per controller")->check(CLI::Range(1, 64));
  app.add_option("--width", o.width, "Window width")->check(CLI::Range(320, 7680));
  app.add_option("--height", o.height, "Window height")->check(CLI::Range(240, 4320));
  app.add_flag("--practice", o.practice, "Skip the start menu and start a practice match");
  app.add_option("--input-script", o.script, "Play scripted input (see game/client/input_script.h)");
  app.add_option("--frames", o.frames, "Quit after this many frames")->check(CLI::Range(1L, 100000000L));
  app.add_option("--frame-time", o.frameTime, "Advance the game by this many seconds per frame (default: the clock)");
  app.add_option("--screenshot", o.screenshot, "Write the last frame to this PNG file");
  app.add_option("--report", o.report, "Write the match state at exit to this JSON file");
  app.add_flag("--no-save", o.noSave, "Do not write settings to the user's config directory");
  CLI11_PARSE(app, argc, argv);

  std::vector<ScriptEvent> script;
  try {
    if (!o.script.empty()) script = loadInputScript(o.script);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sparring: %s\n", e.what());
    return 2;
  }
  if (!script.empty()) o.practice = true;

  SceneDef scene;
  ControllerSettings settings;
  MatchRules rules;
  try {
    scene = loadScene(assetPath("scenes/ring.json"));
    settings = loadControllerSettings(assetPath("controllers/boxer.json"), scene.characters[0].def);
    rules = loadMatchRules(assetPath("rules/match.json"));
  } catch (const AssetError& e) {
    std::fprintf(stderr, "sparring: broken asset: %s\n", e.what());
    return 2;
  }

  glfwSetErrorCallback([](int, const char*) {});
  if (!glfwInit()) {
    std::fprintf(stderr, "sparring: cannot start the windowing system (no display? set DISPLAY or run under xvfb-run)\n");
    return 3;
  }
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  GLFWwindow* window = glfwCreateWindow(o.width, o.height, "Sparring", nullptr, nullptr);
  if (!window) {
    std::fprintf(stderr, "sparring: cannot open an OpenGL 3.3 core window (driver too old, or no display)\n");
    glfwTerminate();
    return 3;
  }
  glfwMakeContextCurrent(window);
  glfwSwapInterval(script.empty() ? 1 : 0);
  static double wheel = 0;
  glfwSetScrollCallback(window, [](GLFWwindow*, double, double dy) { wheel += dy; });

  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGui::GetIO().IniFilename = nullptr;
  ImGui::StyleColorsDark();
  ImGui_ImplGlfw_InitForOpenGL(window, true);
  ImGui_ImplOpenGL3_Init("#version 330");

  int exitCode = 0;
  try {
    Renderer renderer(scene);
    GameSession session(scene, settings, rules, o.difficulty, o.threads);
    session.setSpeed(o.speed);
    const bool lockstep = o.frameTime > 0;  // scripted runs: the game advances with the frames
    if (!lockstep) session.start();
    bool inMenu = !o.practice, showDebug = false, guardKey = false;
    double depth = 0.45, cameraYaw = 0.45, cameraDistance = 2.3, difficulty = o.difficulty;  // behind, above, a little to the side
    Pointer pointer;
    Tutorial tutorial;
    size_t nextEvent = 0;
    long frame = 0;
    auto last = std::chrono::steady_clock::now();
    const auto started = last;
    std::vector<double> frameSeconds;
    const int blueHead = scene.characters[1].def.boneIndex("head");

    while (!glfwWindowShouldClose(window) && (o.frames == 0 || frame < o.frames)) {
      glfwPollEvents();
      int fbw = 0, fbh = 0;
      glfwGetFramebufferSize(window, &fbw, &fbh);
      auto now = std::chrono::steady_clock::now();
      const double wall = std::chrono::duration<double>(now - last).count();
      last = now;
      frameSeconds.push_back(wall);

      // Input: scripted events for this frame, or the live mouse and keyboard.
      std::vector<std::string> keys;
      if (!script.empty()) {
        for (; nextEvent < script.size() && script[nextEvent].frame <= frame; ++nextEvent) {
          const ScriptEvent& e = script[nextEvent];
          const int b = e.arg == "right" ? 1 : 0;
          if (e.type == "down") pointer.down[b] = true, pointer.x = e.x * fbw, pointer.y = e.y * fbh;
          if (e.type == "move") pointer.x = e.x * fbw, pointer.y = e.y * fbh;
          if (e.type == "up") pointer.down[b] = false;
          if (e.type == "key") keys.push_back(e.arg);
          if (e.type == "wheel") wheel += e.x;
          if (e.type == "down") pointer.pressX[b] = pointer.x, pointer.pressY[b] = pointer.y, pointer.pressTime[b] = frame;
        }
      } else if (!ImGui::GetIO().WantCaptureMouse) {
        double cx, cy;
        glfwGetCursorPos(window, &cx, &cy);
        int ww, wh;
        glfwGetWindowSize(window, &ww, &wh);
        pointer.x = cx * fbw / std::max(1, ww);
        pointer.y = cy * fbh / std::max(1, wh);
        for (int b = 0; b < 2; ++b) {
          const bool down = glfwGetMouseButton(window, b == 0 ? GLFW_MOUSE_BUTTON_LEFT : GLFW_MOUSE_BUTTON_RIGHT);
          if (down && !pointer.down[b]) pointer.pressX[b] = pointer.x, pointer.pressY[b] = pointer.y, pointer.pressTime[b] = frame;
          pointer.down[b] = down;
        }
      }
      if (script.empty() && !ImGui::GetIO().WantCaptureKeyboard) {
        static bool was[512] = {};
        auto pressed = [&](int k) {
          const bool d = glfwGetKey(window, k) == GLFW_PRESS;
          const bool edge = d && !was[k];
          was[k] = d;
          return edge;
        };
        if (pressed(GLFW_KEY_P)) keys.push_back("p");
        if (pressed(GLFW_KEY_R)) keys.push_back("r");
        if (pressed(GLFW_KEY_F1)) keys.push_back("f1");
        if (pressed(GLFW_KEY_ESCAPE)) keys.push_back("esc");
        for (int i = 0; i < 5; ++i)
          if (pressed(GLFW_KEY_1 + i)) keys.push_back(std::to_string(i + 1));
        guardKey = glfwGetKey(window, GLFW_KEY_G) == GLFW_PRESS;
        if (glfwGetKey(window, GLFW_KEY_LEFT) == GLFW_PRESS) cameraYaw += 0.02;
        if (glfwGetKey(window, GLFW_KEY_RIGHT) == GLFW_PRESS) cameraYaw -= 0.02;
        if (glfwGetKey(window, GLFW_KEY_EQUAL) == GLFW_PRESS) cameraDistance = std::max(1.2, cameraDistance - 0.02);
        if (glfwGetKey(window, GLFW_KEY_MINUS) == GLFW_PRESS) cameraDistance = std::min(5.0, cameraDistance + 0.02);
      }
      for (const std::string& k : keys) {
        if (k == "g") guardKey = !guardKey;  // scripts toggle the guard
        if (k == "p") session.setPaused(!session.paused());
        if (k == "r") session.restart();
        if (k == "f1") showDebug = !showDebug;
        if (k == "esc") inMenu = true;
        if (k.size() == 1 && k[0] >= '1' && k[0] <= '5') session.setSpeed(kSpeeds[k[0] - '1']);
      }
      depth = std::clamp(depth + 0.02 * wheel, 0.2, 0.8);
      wheel = 0;

      // Camera behind and above red, orbiting about the ring centre.
      const glm::vec3 focus(0.45f, 0, 1.35f);
      const glm::vec3 eye = focus + glm::vec3(-std::cos(cameraYaw) * cameraDistance, -std::sin(cameraYaw) * cameraDistance,
                                              0.35f * cameraDistance);
      const glm::mat4 view = glm::lookAt(eye, focus, glm::vec3(0, 0, 1));
      const glm::mat4 proj = glm::perspective(glm::radians(50.0f), float(fbw) / std::max(1, fbh), 0.05f, 50.0f);

      const GameSession::View published = session.view();
      const Match& match = published.match;
      // Commands from the pointer: a drag moves a hand on the target plane; onto
      // the opponent it is a punch there; a quick flick is a jab at the head.
      if (!inMenu) {
        BoxerCommand command = guardKey ? BoxerCommand::guard() : BoxerCommand::ready();
        for (int b = 0; b < 2; ++b) {
          if (!pointer.down[b]) continue;
          const Ray ray = cursorRay(pointer.x, pointer.y, fbw, fbh, view, proj);
          if (auto hit = pickBone(ray, session.scene(), published.current, 1)) command = BoxerCommand::punch(b, hit->bone, hit->localOffset);
          else command = BoxerCommand::moveHand(b, planePoint(ray, depth));
        }
        static bool wasDown[2] = {false, false};
        for (int b = 0; b < 2; ++b) {
          if (wasDown[b] && !pointer.down[b]) {
            const double dx = pointer.x - pointer.pressX[b], dy = pointer.y - pointer.pressY[b];
            if (frame - pointer.pressTime[b] < 15 && std::hypot(dx, dy) > 0.03 * fbh && dy < 0)
              command = BoxerCommand::punch(b, blueHead);  // flick up: jab at the head
          }
          wasDown[b] = pointer.down[b];
        }
        if (command.type == CommandType::MoveHand) tutorial.moved = true;
        if (command.type == CommandType::Guard) tutorial.guarded = true;
        session.setHumanCommand(command);
        if (lockstep) session.update(o.frameTime);
        if (match.punchesLanded(0) > 0) tutorial.punched = true;
      }

      renderer.beginFrame(fbw, fbh, view, proj);
      renderer.drawScene(published.previous, published.current, published.alpha);
      const BoxerCommand cmd = session.humanCommand();
      if (!inMenu && cmd.type != CommandType::Ready) {
        const auto& path = published.path;
        std::vector<glm::vec3> points;
        for (const auto& p : path) points.emplace_back(p.x(), p.y(), p.z());
        renderer.drawPath(points, {1.0f, 0.85f, 0.2f});
        if (cmd.type == CommandType::MoveHand)
          renderer.drawMarker(glm::vec3(cmd.point.x(), cmd.point.y(), cmd.point.z()), 0.025f, {0.3f, 1.0f, 0.4f});
      }

      ImGui_ImplOpenGL3_NewFrame();
      ImGui_ImplGlfw_NewFrame();
      ImGui::NewFrame();
      if (inMenu) {
        ImGui::SetNextWindowPos(ImVec2(fbw * 0.5f, fbh * 0.5f), ImGuiCond_Always, ImVec2(0.5f, 0.5f));
        ImGui::Begin("Sparring", nullptr, ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoCollapse);
        ImGui::TextUnformatted("Physics boxing: your boxer is steered by an optimizer, not animations.");
        float d = float(difficulty);
        if (ImGui::SliderFloat("AI difficulty", &d, 0, 1)) difficulty = d;
        if (ImGui::Button("Practice vs AI", ImVec2(240, 0))) {
          inMenu = false;
          session.restart();
        }
        ImGui::BeginDisabled();
        ImGui::Button("Host a match", ImVec2(240, 0));
        static char address[64] = "127.0.0.1:7777";
        ImGui::InputText("address:port", address, sizeof address);
        ImGui::Button("Join", ImVec2(240, 0));
        ImGui::EndDisabled();
        ImGui::TextDisabled("Host and Join arrive with networked matches.");
        ImGui::End();
      } else {
        ImGui::SetNextWindowPos(ImVec2(10, 10));
        ImGui::Begin("HUD", nullptr, ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoBackground);
        ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "RED (you)");
        ImGui::ProgressBar(float(match.health(0) / rules.health), ImVec2(260, 0));
        ImGui::TextColored(ImVec4(0.5f, 0.6f, 1, 1), "BLUE (AI %.1f)", difficulty);
        ImGui::ProgressBar(float(match.health(1) / rules.health), ImVec2(260, 0));
        ImGui::Text("Round %d/%d  %.0f s   speed %.2fx%s%s", match.round(), rules.rounds, match.roundTimeLeft(),
                    session.speed(), session.paused() ? "  PAUSED" : "",
                    published.starved ? "  controller starved" : "");
        ImGui::Text("Command: %s", commandName(cmd.type));
        if (match.over())
          ImGui::Text("%s  (R: rematch)", match.winner() < 0 ? "Draw" : match.winner() == 0 ? "You win!" : "Blue wins");
        ImGui::End();
        if (!tutorial.done() && !tutorial.dismissed) {
          ImGui::SetNextWindowPos(ImVec2(fbw - 10.0f, 10), ImGuiCond_Always, ImVec2(1, 0));
          ImGui::Begin("First minute", nullptr, ImGuiWindowFlags_AlwaysAutoResize);
          ImGui::Text("%s Hold the left mouse button and drag: your left hand follows", tutorial.moved ? "[x]" : "[ ]");
          ImGui::Text("%s Hold G to guard your head", tutorial.guarded ? "[x]" : "[ ]");
          ImGui::Text("%s Drag onto the blue boxer's head to punch (or flick up: jab)", tutorial.punched ? "[x]" : "[ ]");
          ImGui::TextDisabled("Wheel: target depth. Arrows, +/-: camera. 1-5: speed. F1: debug.");
          if (ImGui::Button("Got it")) tutorial.dismissed = true;
          ImGui::End();
        }
        if (showDebug) {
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
          ControllerSettings s = session.humanSettings();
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
      }
      ImGui::Render();
      ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
      ++frame;
      if (!o.screenshot.empty() && o.frames > 0 && frame == o.frames && !writeScreenshot(o.screenshot, fbw, fbh)) {
        std::fprintf(stderr, "sparring: cannot write %s\n", o.screenshot.c_str());
        exitCode = 1;
      }
      glfwSwapBuffers(window);
    }

    if (!o.report.empty()) {
      nlohmann::json commands = nlohmann::json::array();
      for (const auto& c : session.commandsReceived()) commands.push_back(commandName(c.type));
      const double medianFrame = median(frameSeconds);
      nlohmann::json report = {{"frames", frame}, {"ticks", session.ticks()}, {"commands_received", commands},
                               {"red_punches_landed", session.view().match.punchesLanded(0)},
                               {"blue_punches_landed", session.view().match.punchesLanded(1)},
                               {"median_frame_ms", medianFrame * 1e3},
                               {"wall_seconds", std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count()}};
      report["red_health"] = session.view().match.health(0);
      report["blue_health"] = session.view().match.health(1);
      std::ofstream(o.report) << report.dump(2) << "\n";
    }
    saveConfig(o, session.speed(), difficulty);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sparring: %s\n", e.what());
    exitCode = 1;
  }
  ImGui_ImplOpenGL3_Shutdown();
  ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext();
  glfwDestroyWindow(window);
  glfwTerminate();
  return exitCode;
}
