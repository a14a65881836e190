#include "game/client/client_options.h"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>

#include "game/name_flag.h"

namespace sparring::client {

namespace {

std::filesystem::path configFile() {
  const char* xdg = std::getenv("XDG_CONFIG_HOME");
  const char* home = std::getenv("HOME");
  std::filesystem::path dir = xdg && *xdg ? xdg : (home ? std::filesystem::path(home) / ".config" : ".");
  return dir / "sparring" / "client.json";
}

}  // namespace

std::filesystem::path replayFolder() {
  const char* xdg = std::getenv("XDG_DATA_HOME");
  const char* home = std::getenv("HOME");
  std::filesystem::path dir = xdg && *xdg ? xdg : (home ? std::filesystem::path(home) / ".local" / "share" : ".");
  return dir / "sparring" / "replays";
}

void loadClientConfig(ClientOptions& o) {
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

void saveClientConfig(const ClientOptions& o, double speed, double difficulty) {
  if (o.noSave) return;
  std::error_code ec;
  std::filesystem::create_directories(configFile().parent_path(), ec);
  std::ofstream out(configFile());
  if (out) out << nlohmann::json{{"speed", speed}, {"difficulty", difficulty}}.dump(2) << "\n";
}

void declareClientOptions(CLI::App& app, ClientOptions& o) {
  NetPlayerOptions& player = o.net.player;
  app.add_option("--speed", o.speed, "Game speed (0.12, 0.16, 0.2, 0.5, 1.0)")->check(CLI::Range(0.05, 2.0));
  app.add_option("--difficulty", o.difficulty, "AI difficulty, 0 to 1")->check(CLI::Range(0.0, 1.0));
  app.add_option("--threads", player.threads, "Rollout threads per controller")->capture_default_str()->check(CLI::Range(1, 64));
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
  app.add_option("--port", o.net.port, "UDP port to host on")->capture_default_str();
  app.add_option("--join", o.join, "Join a networked match at host[:port]");
  app.add_flag("--spectate", o.spectate, "With --join: watch the match from a spectator seat");
  app.add_option("--name", player.name, "Your name in networked matches")->capture_default_str()->check(wireNameCheck());
  app.add_flag("--ready", player.autoReady, "Networked: be ready as soon as you are in the lobby");
  app.add_option("--opponent-model", player.opponentPrediction,
                 "Networked: how the opponent is predicted between the server's state and now (hold, plan, plans; "
                 "docs/netcode.md has the figures)")
      ->transform(CLI::CheckedTransformer(opponentPredictionsByName()))
      ->default_str(opponentPredictionName(player.opponentPrediction));
  app.add_option("--password-file", o.passwordFile,
                 "Networked: the password (this file's first line) a private server asks for, or that your hosted match asks for")
      ->check(CLI::ExistingFile);
  app.add_flag("--join-open", o.net.player.joinOpen,
               "Networked: with a password, still join a server that asks for none (else refused: it may be an impostor)");
  app.add_option("--smoothing", o.net.smoothingSeconds,
                 "Networked: seconds over which a correction of the predicted boxers fades in on screen (0: show each jump)")
      ->capture_default_str()->check(CLI::Range(0.0, 2.0));
  addContentOptions(app, o.content);
}

std::string checkClientOptions(const ClientOptions& o) {
  if (o.host && !o.join.empty()) return "--host and --join exclude each other";
  if (o.spectate && o.join.empty()) return "--spectate watches a match you --join HOST[:PORT]";
  return "";
}

}  // namespace sparring::client
