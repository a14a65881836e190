#pragma once
// The client's window and frame loop: one screen at a time (screens.h), fed each frame
// from the keyboard and mouse or from an input script, and the report at exit.
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <vector>

#include "game/client/client_options.h"
#include "game/client/follow_view.h"
#include "game/client/input_script.h"
#include "game/client/match_context.h"
#include "game/client/screen.h"

struct GLFWwindow;

namespace sparring::client {

// No display, or no OpenGL 3.3 core context.
struct WindowError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class WindowInput;

class ClientApp : public Navigator {
 public:
  // Opens the window and Dear ImGui; throws WindowError.
  ClientApp(const ClientOptions& options, const Content& content, std::vector<ScriptEvent> script);
  ~ClientApp() override;
  ClientApp(const ClientApp&) = delete;
  ClientApp& operator=(const ClientApp&) = delete;

  // The first screen the options ask for, then frames until the window closes, --frames
  // are drawn or a screen quits; then the report. Returns the exit code (2: a file
  // cannot be shown).
  int run();

  void showMenu(const std::string& problem = "") override;
  void playPractice(const std::optional<ReplayReentry>& from = std::nullopt) override;
  void playNetwork(const NetSessionOptions& params) override;
  void quit(int exitCode = 0) override;

 private:
  MatchContext& match();
  void frame(FrameInput& in);
  void report() const;

  const ClientOptions& options_;
  const Content& content_;
  GLFWwindow* window_ = nullptr;
  std::unique_ptr<WindowInput> windowInput_;
  std::optional<ScriptedInput> script_;
  std::unique_ptr<MatchContext> match_;  // made for the first match screen
  std::unique_ptr<Screen> screen_;
  std::function<std::unique_ptr<Screen>()> next_;  // the screen asked for, made between frames
  std::optional<int> quit_;
  long frame_ = 0;
  std::vector<double> frameSeconds_;  // wall time between frames, for the report's median
  std::chrono::steady_clock::time_point started_ = std::chrono::steady_clock::now(), lastFrame_ = started_;
};

}  // namespace sparring::client
