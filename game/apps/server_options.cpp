#include "game/apps/server_options.h"

#include <sstream>

#include "game/name_flag.h"

namespace sparring {

void declareServerOptions(CLI::App& app, ServerCommand& c) {
  ServerOptions& o = c.server;
  app.add_option("--port", o.port, "UDP port")->capture_default_str();
  app.add_option("--bind", o.bindAddress, "Local address to listen on (default: all)");
  app.add_option("--name", o.name, "Server name shown to players")->capture_default_str()->check(wireNameCheck());
  app.add_option("--speed", o.gameSpeed, "Game speed: simulated seconds per wall second")->capture_default_str()->check(CLI::Range(0.05, 4.0));
  addContentOptions(app, c.content);
  app.add_option("--rounds", c.rounds, "Override the rules' number of rounds")->check(CLI::Range(1, 99));
  app.add_option("--round-seconds", c.roundSeconds, "Override the rules' round length (simulated s)")->check(CLI::Range(5.0, 3600.0));
  app.add_option("--spectators", o.maxSpectators, "Spectator seats")->capture_default_str()->check(CLI::Range(0, 256));
  app.add_option("--matches", o.matches, "Exit after this many matches (0: serve forever)")->capture_default_str()->check(CLI::Range(0, 1000000));
  app.add_option("--input-delay", o.inputDelayTicks, "Ticks clients keep their inputs ahead by")->capture_default_str()->check(CLI::Range(1, 30));
  app.add_option("--handshake-timeout", o.handshakeTimeout, "Seconds a new connection has to finish the handshake")->capture_default_str()->check(CLI::Range(0.2, 60.0));
  app.add_option("--reconnect-grace", o.reconnectGrace, "Seconds a dropped player may take the slot back")->capture_default_str()->check(CLI::Range(0.0, 600.0));
  app.add_option("--lobby-timeout", o.lobbyTimeout,
                 "Seconds a seated player may stay not ready while the opponent is ready, before the seat is freed (0: for ever)")
      ->capture_default_str()->check(CLI::Range(0.0, 86400.0));
  app.add_option("--password-file", c.passwordFile,
                 "Private match: joining needs the password on this file's first line (proven by a PAKE, CPace; "
                 "it never crosses the wire)")
      ->check(CLI::ExistingFile);
  app.add_option("--ban-file", o.banFile, "Refuse connections from the IPv4 addresses in this file (one per line, # comments); "
                                          "re-read on SIGHUP")
      ->check(CLI::ExistingFile);
  app.add_option("--replays", o.replayDir, "Write each match's replay into this folder (check one with sparring-bench replay --verify FILE)");
  app.add_option("--replay-keep", o.replayKeep, "Keep at most this many replays in --replays (the oldest go first)")->capture_default_str()->check(CLI::Range(1, 10000000));
  app.add_option("--replay-max-mib", c.replayMiB, "Keep at most this many MiB of replays in --replays")->capture_default_str()->check(CLI::Range(1, 100000000));
  app.add_option("--max-per-address", o.maxPeersPerHost, "Connections one IP address may hold (players, spectators and joining)")->capture_default_str()->check(CLI::Range(1, 1000));
  app.allow_config_extras(CLI::config_extras_mode::error);  // a misspelt key is an error, not ignored
  app.set_config("--config", "", "Read options from this file (KEY = VALUE lines, as deploy/sparring-server.conf); flags override it");
  app.add_flag("--quiet", c.quiet, "Log only results and problems");
  app.add_option("--status", c.statusOf,
                 "Do not serve: ask the server at HOST[:PORT] for its status (name, version, players, spectators, match "
                 "state), or every server on the local network with 'lan' (on --port); exit 1 if none answers");
  app.add_option("--status-timeout", c.statusSeconds, "With --status: seconds to wait for answers")->capture_default_str()->check(CLI::Range(0.1, 30.0));
}

ServerCommand parseServerConfig(const std::string& text) {
  ServerCommand c;
  CLI::App app;
  declareServerOptions(app, c);
  std::istringstream in(text);
  app.parse_from_stream(in);
  return c;
}

}  // namespace sparring
