#include "game/client/client_app.h"

#include <GLFW/glfw3.h>
#include <imgui.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>

#include <cstdio>

#include "game/client/client_report.h"
#include "game/client/policy_playback.h"
#include "game/client/screens.h"
#include "game/client/window_input.h"
#include "game/stats.h"

namespace sparring::client {

ClientApp::ClientApp(const ClientOptions& o, const Content& content, std::vector<ScriptEvent> script)
    : options_(o), content_(content) {
  if (!script.empty()) script_.emplace(std::move(script));
  glfwSetErrorCallback([](int, const char*) {});
  if (!glfwInit()) throw WindowError("cannot start the windowing system (no display? set DISPLAY or run under xvfb-run)");
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  window_ = glfwCreateWindow(o.width, o.height, "Sparring", nullptr, nullptr);
  if (!window_) {
    glfwTerminate();
    throw WindowError("cannot open an OpenGL 3.3 core window (driver too old, or no display)");
  }
  glfwMakeContextCurrent(window_);
  glfwSwapInterval(script_ ? 0 : 1);
  windowInput_ = std::make_unique<WindowInput>(window_);
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGui::GetIO().IniFilename = nullptr;
  ImGui::StyleColorsDark();
  ImGui_ImplGlfw_InitForOpenGL(window_, true);
  ImGui_ImplOpenGL3_Init("#version 330");
}

ClientApp::~ClientApp() {
  screen_.reset();  // its GL objects and threads go while the context is alive
  match_.reset();
  ImGui_ImplOpenGL3_Shutdown();
  ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext();
  glfwDestroyWindow(window_);
  glfwTerminate();
}

MatchContext& ClientApp::match() {
  if (!match_) match_ = std::make_unique<MatchContext>(content_, options_);
  return *match_;
}

void ClientApp::showMenu(const std::string& problem) {
  next_ = [this, problem] { return makeMenuScreen(match(), *this, problem); };
}

void ClientApp::playPractice(const std::optional<ReplayReentry>& from) {
  next_ = [this, from] {
    PracticeSession& p = match().practice;
    if (from) p.restartFrom(from->state, from->score);
    else if (screen_) p.restart();  // a rematch; the first match is fresh already
    return makePracticeScreen(match(), *this);
  };
}

void ClientApp::playNetwork(const NetSessionOptions& params) {
  next_ = [this, params]() -> std::unique_ptr<Screen> {
    screen_.reset();  // one networked match at a time: the old one leaves first
    try {
      return makeNetworkScreen(match(), *this, params);
    } catch (const std::exception& e) {
      return makeMenuScreen(match(), *this, e.what());
    }
  };
}

void ClientApp::quit(int exitCode) { quit_ = exitCode; }

int ClientApp::run() {
  const ClientOptions& o = options_;
  try {
    if (!o.replay.empty()) {
      screen_ = makeReplayScreen(o.replay, content_, *this, o.reenterAt);
    } else if (!o.view.empty() && !o.strip.empty()) {
      if (isPolicyFile(o.view)) throw ScreenError("--strip is for a gait cycle; " + o.view + " is a policy file");
      int w = 0, h = 0;
      glfwGetFramebufferSize(window_, &w, &h);
      return writeCycleStrip(o.view, o.content.assets, o.strip, w, h);
    } else if (!o.view.empty()) {
      screen_ = isPolicyFile(o.view) ? makePolicyScreen(o.view, o.content.assets, *this)
                                     : makeCycleScreen(o.view, o.content.assets, *this);
    } else if (o.host || !o.join.empty()) {
      NetSessionOptions p = o.net;
      p.host = o.host, p.address = o.join, p.spectate = o.spectate, p.speed = o.speed;
      playNetwork(p);
    } else if (o.practice || script_) {
      playPractice();
    } else {
      showMenu();
    }
  } catch (const ScreenError& e) {
    std::fprintf(stderr, "sparring: %s\n", e.what());
    return 2;
  }

  FrameClock clock(o.frameTime);
  int exitCode = 0;
  const auto scriptFrame = [&] { return script_ ? script_->frame() : frame_; };
  while (!glfwWindowShouldClose(window_) && (o.frames == 0 || scriptFrame() < o.frames)) {
    if (next_) screen_ = std::exchange(next_, nullptr)();
    if (quit_) break;
    if (!screen_) break;
    glfwPollEvents();
    FrameInput in;
    in.view.frame = frame_;
    glfwGetFramebufferSize(window_, &in.view.width, &in.view.height);
    const auto now = std::chrono::steady_clock::now();
    frameSeconds_.push_back(std::chrono::duration<double>(now - lastFrame_).count());
    lastFrame_ = now;
    in.view.now = o.frameTime > 0 ? frame_ * o.frameTime : std::chrono::duration<double>(now - started_).count();
    in.seconds = clock.next();
    in.lockstep = o.frameTime > 0;
    if (script_) script_->play(in, screen_->ticksPlayed());
    else windowInput_->poll(in);

    screen_->update(in);
    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    screen_->draw(in.view);
    const bool waiting = script_ && script_->waiting();
    const bool lastFrame = o.frames > 0 && !waiting && scriptFrame() + 1 >= o.frames;
    if (!presentFrame(window_, o.screenshot, lastFrame ? frame_ + 1 : 0, frame_, in.view.width, in.view.height)) exitCode = 1;
    if (script_) script_->endFrame();
    if (script_ && script_->waitedTooLong()) {
      std::fprintf(stderr, "sparring: the input script waited %.0f s for tick %u (the match is at tick %u); giving up\n",
                   ScriptedInput::kWaitSeconds, script_->waitingForTick(), script_->lastTickSeen());
      exitCode = 1;
      break;
    }
  }
  if (quit_ && *quit_ != 0) exitCode = *quit_;
  if (!o.report.empty() && match_) report();
  if (match_) saveClientConfig(o, match_->practice.speed(), match_->difficulty);
  return exitCode;
}

void ClientApp::report() const {
  ClientRun run;
  run.frames = frame_;
  run.medianFrameSeconds = median(frameSeconds_);
  run.wallSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
  run.hitFrames = match_->hitFrames;
  const Sound& sound = match_->sound;
  run.sound = sound.available() ? (sound.muted() ? "muted" : "on") : "none";
  run.lanServers = match_->lan.servers();
  const NetSession* net = screen_ ? screen_->network() : nullptr;
  const std::optional<NetSession::View> view = net ? std::optional(net->view()) : std::nullopt;
  const ClientSession& active = net ? static_cast<const ClientSession&>(*net) : match_->practice;
  writeClientReport(options_.report, clientReport(run, match_->practice, active, view ? &*view : nullptr));
}

}  // namespace sparring::client
