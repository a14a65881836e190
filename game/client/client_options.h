#pragma once
// The client's options: one table (declareClientOptions) read by the command line, with
// the speed and difficulty persisted between runs in the user's config directory.
#include <CLI/CLI.hpp>
#include <cstdint>
#include <filesystem>
#include <string>

#include "game/client/net_session.h"
#include "game/content_options.h"

namespace sparring::client {

struct ClientOptions {
  double speed = 0.5, difficulty = 0.5;
  double frameTime = 0;           // > 0: advance the game this much per frame (scripted runs)
  int width = 1280, height = 720;
  long frames = 0;                // quit after this many (0: when the window closes)
  std::string script, screenshot, hitScreenshot, report;
  std::string view, strip, replay;
  long reenterAt = -1;
  bool practice = false, noSave = false, noShadows = false, mute = false;
  bool host = false, spectate = false;
  std::string join, passwordFile;
  NetSessionOptions net;                  // the networked match's defaults: port, name, threads, model, smoothing
  ContentOptions content;
};

void declareClientOptions(CLI::App& app, ClientOptions& o);
// After parsing: the combinations that make no sense, as a message (empty: fine).
std::string checkClientOptions(const ClientOptions& o);

// Practice replays: $XDG_DATA_HOME/sparring/replays (else ~/.local/share/...).
std::filesystem::path replayFolder();
// Speed and difficulty: read before the flags (which override), written on exit.
void loadClientConfig(ClientOptions& o);
void saveClientConfig(const ClientOptions& o, double speed, double difficulty);

}  // namespace sparring::client
