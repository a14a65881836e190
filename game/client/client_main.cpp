// sparring: the game client. A practice match against the AI with click-and-drag
// control (left mouse: left hand, right mouse: right hand; drag onto the opponent to
// punch there), after Dear ImGui's example_glfw_opengl3 main loop.
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <optional>
#include <fstream>
#include <glm/gtc/matrix_transform.hpp>
#include <nlohmann/json.hpp>

#include "controllers/boxer_settings.h"
#include "engine/asset_error.h"
#include "game/content_options.h"
#include "game/client/cycle_viewer.h"
#include "game/replay.h"
#include "game/client/policy_playback.h"
#include "game/client/practice_session.h"
#include "game/client/hud.h"
#include "game/client/gl.h"
#include "game/client/input_script.h"
#include "game/client/net_session.h"
#include "game/client/picking.h"
#include "game/client/pointer_commands.h"
#include "game/client/renderer.h"
#include "game/client/sound.h"
#include "net/join_password.h"
#include "game/stats.h"

using namespace sparring;
using namespace sparring::client;

namespace {

struct Options {
  double speed = 0.5, difficulty = 0.5, frameTime = 0;
  int width = 1280, height = 720, threads = 2;
  long frames = 0;
  std::string script, screenshot, report, view, strip, replay;
  long reenterAt = -1;
  bool practice = false, noSave = false;
  // Networked play.
  bool host = false, ready = false, spectate = false;
  OpponentPrediction opponentModel = NetPlayerOptions{}.opponentPrediction;
  double smoothing = NetParams{}.smoothingSeconds;
  std::string passwordFile;
  bool noShadows = false, mute = false;
  std::string hitScreenshot;
  uint16_t port = net::kDefaultPort;
  std::string join, name = "player";
  ContentOptions content;
};

// Practice replays: $XDG_DATA_HOME/sparring/replays (else ~/.local/share/...).
std::filesystem::path replayFolder() {
  const char* xdg = std::getenv("XDG_DATA_HOME");
  const char* home = std::getenv("HOME");
  std::filesystem::path dir = xdg && *xdg ? xdg : (home ? std::filesystem::path(home) / ".local" / "share" : ".");
  return dir / "sparring" / "replays";
}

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


}  // namespace

int main(int argc, char** argv) {
  Options o;
  loadConfig(o);
  CLI::App app{"sparring: physics boxing against the AI. Left mouse drags the left hand, right mouse the right "
               "hand; drag onto the opponent to punch there. G guard, P pause, R rematch, 1-5 speed, F1 debug, F5 save a replay, M sound."};
  app.add_option("--speed", o.speed, "Game speed (0.12, 0.16, 0.2, 0.5, 1.0)")->check(CLI::Range(0.05, 2.0));
  app.add_option("--difficulty", o.difficulty, "AI difficulty, 0 to 1")->check(CLI::Range(0.0, 1.0));
  app.add_option("--threads", o.threads, "Rollout threads per controller")->check(CLI::Range(1, 64));
  app.add_option("--width", o.width, "Window width")->check(CLI::Range(320, 7680));
  app.add_option("--height", o.height, "Window height")->check(CLI::Range(240, 4320));
  app.add_option("--view", o.view, "Show a gait cycle (a cycle.json of sparring-lab gait), play a trained policy (a policy.json of sparring-lab train) or replay a high-level controller's episode (a result.json of sparring-lab hlc) in 3D instead of playing");
  app.add_option("--replay", o.replay, "Play a recorded match (sparring-server --replays, or a practice match: F5 saves one, the last 5 are kept in " +
                                          replayFolder().string() + "); E re-enters it as a practice match");
  app.add_option("--reenter-at", o.reenterAt, "With --replay: seek to this tick and re-enter at once (scripts)")->check(CLI::Range(0L, 100000000L));
  app.add_option("--strip", o.strip, "With --view: write 6 snapshots across the cycle to this PNG and quit");
  app.add_flag("--practice", o.practice, "Skip the start menu and start a practice match");
  app.add_option("--input-script", o.script, "Play scripted input (see game/client/input_script.h)");
  app.add_option("--frames", o.frames, "Quit after this many frames")->check(CLI::Range(1L, 100000000L));
  app.add_option("--frame-time", o.frameTime, "Advance the game by this many seconds per frame (default: the clock)");
  app.add_option("--screenshot", o.screenshot, "Write the last frame to this PNG file");
  app.add_option("--hit-screenshot", o.hitScreenshot, "Write the scene 3 frames into the first landed punch's flash to this PNG file (tests)");
  app.add_option("--report", o.report, "Write the match state at exit to this JSON file");
  app.add_flag("--mute", o.mute, "No sound (M toggles it in the game)");
  app.add_flag("--no-shadows", o.noShadows, "Draw without the shadow map (faster on software OpenGL)");
  app.add_flag("--no-save", o.noSave, "Do not write settings to the user's config directory, nor keep practice replays");
  app.add_flag("--host", o.host, "Host a networked match (a listen server) and play in it");
  app.add_option("--port", o.port, "UDP port to host on")->capture_default_str();
  app.add_option("--join", o.join, "Join a networked match at host[:port]");
  app.add_flag("--spectate", o.spectate, "With --join: watch the match from a spectator seat");
  app.add_option("--name", o.name, "Your name in networked matches")->capture_default_str();
  app.add_flag("--ready", o.ready, "Networked: be ready as soon as you are in the lobby");
  app.add_option("--opponent-model", o.opponentModel,
                 "Networked: how the opponent is predicted between the server's state and now (hold, plan, plans; "
                 "sparring-bench netmatch --opponent-model measures them)")
      ->transform(CLI::CheckedTransformer(opponentPredictionsByName()))
      ->default_str(opponentPredictionName(o.opponentModel));
  app.add_option("--password-file", o.passwordFile,
                 "Networked: the password (this file's first line) a private server asks for, or that your hosted match asks for")
      ->check(CLI::ExistingFile);
  app.add_option("--smoothing", o.smoothing,
                 "Networked: seconds over which a correction of the predicted boxers fades in on screen (0: show each jump)")
      ->capture_default_str()->check(CLI::Range(0.0, 2.0));
  addContentOptions(app, o.content);
  CLI11_PARSE(app, argc, argv);

  std::vector<ScriptEvent> script;
  try {
    if (!o.script.empty()) script = loadInputScript(o.script);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sparring: %s\n", e.what());
    return 2;
  }
  if (!script.empty() && !o.host && o.join.empty()) o.practice = true;
  if (o.host && !o.join.empty()) {
    std::fprintf(stderr, "sparring: --host and --join exclude each other\n");
    return 2;
  }
  if (o.spectate && o.join.empty()) {
    std::fprintf(stderr, "sparring: --spectate watches a match you --join HOST[:PORT]\n");
    return 2;
  }

  Content content;
  try {
    content = o.content.load();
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
  std::optional<ReplayReentry> reenter;
  bool replayOnly = false;
  if (!o.replay.empty()) {
    ViewerOptions view{o.replay, o.content.assets, o.screenshot, "", o.frames, o.frameTime};
    view.reenterAt = o.reenterAt;
    exitCode = runReplayViewer(window, view, content, &reenter);
    replayOnly = !reenter;
    if (reenter) o.practice = true;
  }
  if (replayOnly) {
    // the viewer was all
  } else if (!o.view.empty()) {
    const ViewerOptions view{o.view, o.content.assets, o.screenshot, o.strip, o.frames, o.frameTime};
    exitCode = isPolicyFile(o.view) ? runPolicyViewer(window, view) : runCycleViewer(window, view);
  } else try {
    const SceneDef& scene = content.scene;
    const MatchRules& rules = content.rules;
    Renderer renderer(scene, Renderer::Stage::Ring, !o.noShadows);
    PracticeSession session(content, o.difficulty, o.threads);
    session.setSpeed(o.speed);
    if (!o.noSave) session.setAutosave(replayFolder().string(), 5);
    if (reenter) session.restartFrom(reenter->state, reenter->score);
    std::string toast;
    double toastUntil = 0;
    const bool lockstep = o.frameTime > 0;  // scripted runs: the game advances with the frames
    if (!lockstep) session.start();
    bool inMenu = !o.practice, showDebug = false, guardKey = false;
    double depth = 0.45, cameraYaw = 0.45, cameraDistance = 2.3, difficulty = o.difficulty;  // behind, above, a little to the side
    PointerFrame pointer;
    PointerCommands pointerCommands;
    Tutorial tutorial;
    size_t nextEvent = 0;
    long frame = 0;
    auto last = std::chrono::steady_clock::now();
    const auto started = last;
    std::vector<double> frameSeconds;
    std::unique_ptr<NetSession> net;
    std::string netError;
    static char address[64] = "127.0.0.1:27960";
    static char password[net::kMaxPasswordBytes + 1] = "";  // every password a file may hold fits
    if (!o.passwordFile.empty()) {
      try {
        std::snprintf(password, sizeof password, "%s", net::readPasswordFile(o.passwordFile).c_str());
      } catch (const std::exception& e) {
        std::fprintf(stderr, "sparring: %s\n", e.what());
        return 2;
      }
    }
    LanBrowser lan;
    HitFeedback hitFeedback(content.rules.health);
    std::vector<long> hitFrames;  // frames where a landed punch's effects began (the report's hit_frames)
    Sound sound(o.mute);
    if (!sound.problem().empty()) std::fprintf(stderr, "sparring: %s\n", sound.problem().c_str());
    int bellRound = 0;
    bool bellOver = false;
    auto startNet = [&](bool host, const std::string& where, bool spectate = false) {
      NetParams p;
      p.host = host;
      p.port = o.port;
      p.address = where;
      p.speed = session.speed();
      p.spectate = spectate;
      p.smoothingSeconds = o.smoothing;
      p.player.name = o.name;
      p.player.threads = o.threads;
      p.player.autoReady = o.ready;
      p.player.opponentPrediction = o.opponentModel;
      p.player.password = password;
      try {
        net.reset();
        session.setPaused(true);  // the practice match waits (and leaves the CPU to the planner)
        net = std::make_unique<NetSession>(content, p);
        netError.clear();
        inMenu = false;
      } catch (const std::exception& e) {
        netError = e.what();
        inMenu = true;
      }
    };
    if (o.host || !o.join.empty()) startNet(o.host, o.join, o.spectate);

    // The script's clock: it stands still while a `wait tick N` waits, and --frames
    // counts it, so that scripted tests follow the match rather than the wall clock.
    long scriptFrame = 0;
    bool scriptWaiting = false;
    auto waitStarted = std::chrono::steady_clock::now();
    constexpr double kScriptWaitSeconds = 120;
    const auto clockFrame = [&] { return script.empty() ? frame : scriptFrame; };
    while (!glfwWindowShouldClose(window) && (o.frames == 0 || clockFrame() < o.frames)) {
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
        for (; nextEvent < script.size() && script[nextEvent].frame <= scriptFrame; ++nextEvent) {
          const ScriptEvent& e = script[nextEvent];
          if (e.type == "wait") {
            const uint32_t played = net ? net->view().tick : static_cast<uint32_t>(session.ticks());
            if (played < static_cast<uint32_t>(e.x)) {
              if (!scriptWaiting) waitStarted = std::chrono::steady_clock::now();
              scriptWaiting = true;
              break;
            }
            scriptWaiting = false;
            continue;
          }
          const int b = e.arg == "right" ? 1 : 0;
          if (e.type == "down") pointer.down[b] = true, pointer.x = e.x * fbw, pointer.y = e.y * fbh;
          if (e.type == "move") pointer.x = e.x * fbw, pointer.y = e.y * fbh;
          if (e.type == "up") pointer.down[b] = false;
          if (e.type == "key") keys.push_back(e.arg);
          if (e.type == "wheel") wheel += e.x;
        }
      } else if (!ImGui::GetIO().WantCaptureMouse) {
        double cx, cy;
        glfwGetCursorPos(window, &cx, &cy);
        int ww, wh;
        glfwGetWindowSize(window, &ww, &wh);
        pointer.x = cx * fbw / std::max(1, ww);
        pointer.y = cy * fbh / std::max(1, wh);
        for (int b = 0; b < 2; ++b)
          pointer.down[b] = glfwGetMouseButton(window, b == 0 ? GLFW_MOUSE_BUTTON_LEFT : GLFW_MOUSE_BUTTON_RIGHT);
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
        if (pressed(GLFW_KEY_F5)) keys.push_back("f5");
        if (pressed(GLFW_KEY_M)) keys.push_back("m");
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
        if (k == "f1") showDebug = !showDebug;
        if (k == "m") {
          sound.setMuted(!sound.muted());
          toast = sound.muted() ? "sound off (M)" : "sound on (M)";
          toastUntil = glfwGetTime() + 2;
        }
        if (k == "esc") inMenu = true, net.reset();
        if (net) continue;  // the server owns pause, rematch and speed
        if (k == "p") session.setPaused(!session.paused());
        if (k == "r") session.restart();
        if (k == "f5") {  // save the practice match so far
          const auto t = std::time(nullptr);
          char stamp[32];
          std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&t));
          const std::filesystem::path file = replayFolder() / ("saved-" + std::string(stamp) + ".replay");
          try {
            std::filesystem::create_directories(file.parent_path());
            saveReplay(session.replay(), file.string());
            toast = "replay saved: " + file.string();
          } catch (const std::exception& e) {
            toast = std::string("cannot save the replay: ") + e.what();
          }
          std::fprintf(stderr, "sparring: %s\n", toast.c_str());
          toastUntil = glfwGetTime() + 4;
        }
        if (k.size() == 1 && k[0] >= '1' && k[0] <= '5') session.setSpeed(kSpeeds[k[0] - '1']);
      }
      depth = std::clamp(depth + 0.02 * wheel, 0.2, 0.8);
      wheel = 0;

      // Practice or networked: the frame loop only sees the session's seam.
      MatchSession& active = net ? static_cast<MatchSession&>(*net) : session;
      const NetSession::View netView = net ? net->view() : NetSession::View{};
      const SessionView shown = active.sessionView();
      const int self = shown.self, opponent = 1 - self;

      // Camera behind and above our boxer, orbiting about the ring centre.
      const glm::vec3 focus(0.45f, 0, 1.35f);
      const double yaw = cameraYaw + (self == 1 ? M_PI : 0.0);
      const glm::vec3 eye = focus + glm::vec3(-std::cos(yaw) * cameraDistance, -std::sin(yaw) * cameraDistance,
                                              0.35f * cameraDistance);
      const glm::mat4 view = glm::lookAt(eye, focus, glm::vec3(0, 0, 1));
      // Hit effects run on the frame clock (fixed steps under --frame-time, so screenshots repeat).
      const double effectsNow = o.frameTime > 0 ? frame * o.frameTime
                                                : std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
      const glm::mat4 proj = glm::perspective(glm::radians(50.0f), float(fbw) / std::max(1, fbh), 0.05f, 50.0f);

      if (!inMenu) {
        pointer.frame = frame;
        pointer.width = fbw, pointer.height = fbh;
        pointer.view = view, pointer.projection = proj;
        pointer.depth = depth;
        pointer.guard = guardKey;
        const BoxerCommand command = pointerCommands.update(pointer, scene, shown.current, opponent);
        if (command.type == CommandType::MoveHand) tutorial.moved = true;
        if (command.type == CommandType::Guard) tutorial.guarded = true;
        active.setHumanCommand(command);
        if (!net && lockstep) session.update(o.frameTime);
        if (shown.score.landed[self] > 0) tutorial.punched = true;
      }

      // Practice draws the practice match even from the menu; a networked view waits for its first state.
      const SessionView& drawn = net && !shown.haveState ? session.sessionView() : shown;
      const long hitsBefore = hitFeedback.lastSerial();
      hitFeedback.update(drawn.hits, drawn.score.health, effectsNow);
      if (hitFeedback.lastSerial() > hitsBefore) {
        hitFrames.push_back(frame);
        for (const HitMark& h : drawn.hits)
          if (h.serial > hitsBefore) sound.punch(std::clamp(4 * h.damage / content.rules.health, 0.0, 1.0));
      }
      // The bell at each round's start and at the end of the match.
      if (drawn.haveState && ((drawn.score.round != bellRound && drawn.score.round > 0 && !drawn.over) || (drawn.over && !bellOver))) sound.bell();
      bellRound = drawn.score.round, bellOver = drawn.over;
      const Eigen::Vector3d shake = hitFeedback.shake(effectsNow);
      const glm::mat4 shakenView = glm::translate(view, glm::vec3(float(shake.x()), float(shake.y()), float(shake.z())));
      renderer.beginFrame(fbw, fbh, shakenView, proj);
      renderer.drawScene(drawn.previous, drawn.current, drawn.alpha);
      for (const HitFeedback::Spot& spot : hitFeedback.spots(effectsNow)) {
        const float h = spot.heat;
        renderer.drawMarker(glm::vec3(spot.position.x(), spot.position.y(), spot.position.z()), spot.radius,
                            {1.0f, 0.45f + 0.5f * h, 0.1f + 0.7f * h * h}, /*onTop=*/true);
      }
      // A tenth of a second into the first landed punch's flash.
      if (!o.hitScreenshot.empty() && !hitFrames.empty() && hitFrames.front() + 3 == frame && !writeScreenshot(o.hitScreenshot, fbw, fbh))
        std::fprintf(stderr, "sparring: cannot write %s\n", o.hitScreenshot.c_str());
      const BoxerCommand cmd = active.humanCommand();
      if (!inMenu && cmd.type != CommandType::Ready) {
        const auto& path = drawn.path;
        std::vector<glm::vec3> points;
        for (const auto& p : path) points.emplace_back(p.x(), p.y(), p.z());
        renderer.drawPath(points, {1.0f, 0.85f, 0.2f});
        if (cmd.type == CommandType::MoveHand)
          renderer.drawMarker(glm::vec3(cmd.point.x(), cmd.point.y(), cmd.point.z()), 0.025f, {0.3f, 1.0f, 0.4f});
      }

      ImGui_ImplOpenGL3_NewFrame();
      ImGui_ImplGlfw_NewFrame();
      ImGui::NewFrame();
      lan.poll();
      if (inMenu) {
        if (!lan.searched() && !lan.searching()) lan.refresh(o.port);
        ImGui::SetNextWindowPos(ImVec2(fbw * 0.5f, fbh * 0.5f), ImGuiCond_Always, ImVec2(0.5f, 0.5f));
        ImGui::Begin("Sparring", nullptr, ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoCollapse);
        ImGui::TextUnformatted("Physics boxing: your boxer is steered by an optimizer, not animations.");
        float d = float(difficulty);
        if (ImGui::SliderFloat("AI difficulty", &d, 0, 1)) difficulty = d;
        if (ImGui::Button("Practice vs AI", ImVec2(240, 0))) {
          inMenu = false;
          session.restart();
        }
        ImGui::Separator();
        if (ImGui::Button("Host a match", ImVec2(240, 0))) startNet(true, "");
        ImGui::SameLine();
        ImGui::TextDisabled("UDP port %u, speed %.2fx", unsigned(o.port), session.speed());
        ImGui::InputText("address:port", address, sizeof address);
        ImGui::InputText("password (private matches)", password, sizeof password, ImGuiInputTextFlags_Password);
        if (ImGui::Button("Join", ImVec2(240, 0))) startNet(false, address);
        ImGui::SameLine();
        if (ImGui::Button("Watch", ImVec2(120, 0))) startNet(false, address, true);
        drawLanList(lan, o.port, [&](const std::string& where, bool spectate) { startNet(false, where, spectate); });
        if (!netError.empty()) ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "%s", netError.c_str());
        ImGui::End();
      } else if (net) {
        drawNetHud(netView, *net, rules, fbw, hitFeedback);
      } else {
        drawPracticeHud(session, difficulty, cmd, hitFeedback);
        if (!tutorial.done() && !tutorial.dismissed) drawTutorial(tutorial, fbw);
        if (showDebug) drawControllerPanel(session);
      }
      if (!toast.empty() && glfwGetTime() < toastUntil) {
        ImGui::SetNextWindowPos(ImVec2(fbw * 0.5f, fbh - 40.0f), ImGuiCond_Always, ImVec2(0.5f, 1.0f));
        ImGui::Begin("toast", nullptr, ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoTitleBar | ImGuiWindowFlags_NoInputs);
        ImGui::TextUnformatted(toast.c_str());
        ImGui::End();
      }
      const bool lastFrame = o.frames > 0 && !scriptWaiting && clockFrame() + 1 >= o.frames;
      if (!presentFrame(window, o.screenshot, lastFrame ? frame + 1 : 0, frame, fbw, fbh)) exitCode = 1;
      if (!script.empty() && !scriptWaiting) ++scriptFrame;
      if (scriptWaiting && std::chrono::duration<double>(std::chrono::steady_clock::now() - waitStarted).count() > kScriptWaitSeconds) {
        std::fprintf(stderr, "sparring: the input script waited %.0f s for its tick; giving up\n", kScriptWaitSeconds);
        exitCode = 1;
        break;
      }
    }

    if (!o.report.empty()) {
      nlohmann::json commands = nlohmann::json::array();
      const MatchSession& active = net ? static_cast<MatchSession&>(*net) : session;
      for (const auto& c : active.commandsReceived()) commands.push_back(commandName(c.type));
      const double medianFrame = median(frameSeconds);
      nlohmann::json report = {{"frames", frame}, {"ticks", session.ticks()}, {"commands_received", commands},
                               {"red_punches_landed", session.view().match.punchesLanded(0)},
                               {"blue_punches_landed", session.view().match.punchesLanded(1)},
                               {"median_frame_ms", medianFrame * 1e3},
                               {"wall_seconds", std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count()}};
      report["hit_frames"] = hitFrames;
      report["sound"] = sound.available() ? (sound.muted() ? "muted" : "on") : "none";
      report["lan_servers"] = nlohmann::json::array();
      for (const auto& f : lan.servers()) report["lan_servers"].push_back({{"address", f.address}, {"name", f.status.name}});
      report["red_health"] = session.view().match.health(0);
      report["blue_health"] = session.view().match.health(1);
      if (net) {
        const NetSession::View v = net->view();
        report["net_status"] = statusName(v.status);
        report["net_slot"] = v.slot;
        report["net_health"] = {v.match.health[0], v.match.health[1]};
        report["net_punches_landed"] = {v.match.landed[0], v.match.landed[1]};
        report["net_match_over"] = v.over;
        report["net_round_time_left"] = v.match.roundTimeLeft;
        report["net_tick"] = v.tick;
        report["net_correction_mm"] = v.correctionMm;
        report["net_smoothing_mm"] = v.smoothingMm;
        report["net_lead"] = v.lead;
      }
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
