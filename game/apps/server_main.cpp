// sparring-server: the headless dedicated server. Hosts one match for two players
// plus spectators; logs joins, leaves and results; runs until interrupted (or for
// --matches matches).
#include <CLI/CLI.hpp>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <thread>

#include "game/apps/cli_main.h"
#include "game/apps/content_options.h"
#include "game/net/match_server.h"
#include "net/status_query.h"

namespace {
volatile std::sig_atomic_t g_stop = 0, g_reload = 0;
void onSignal(int) { g_stop = 1; }
void onHangUp(int) { g_reload = 1; }
}  // namespace

int main(int argc, char** argv) {
  using namespace sparring;
  CLI::App app{"sparring-server: hosts a Sparring match for two players and spectators on a UDP port"};
  ServerOptions o;
  ContentOptions content;
  int rounds = 0;
  double roundSeconds = 0;
  bool quiet = false;
  std::string statusOf;
  double statusSeconds = 2;
  app.add_option("--port", o.port, "UDP port")->capture_default_str();
  app.add_option("--bind", o.bindAddress, "Local address to listen on (default: all)");
  app.add_option("--name", o.name, "Server name shown to players")->capture_default_str();
  app.add_option("--speed", o.gameSpeed, "Game speed: simulated seconds per wall second")->capture_default_str()->check(CLI::Range(0.05, 4.0));
  addContentOptions(app, content);
  app.add_option("--rounds", rounds, "Override the rules' number of rounds")->check(CLI::Range(1, 99));
  app.add_option("--round-seconds", roundSeconds, "Override the rules' round length (simulated s)")->check(CLI::Range(5.0, 3600.0));
  app.add_option("--spectators", o.maxSpectators, "Spectator seats")->capture_default_str()->check(CLI::Range(0, 256));
  app.add_option("--matches", o.matches, "Exit after this many matches (0: serve forever)")->capture_default_str()->check(CLI::Range(0, 1000000));
  app.add_option("--input-delay", o.inputDelayTicks, "Ticks clients keep their inputs ahead by")->capture_default_str()->check(CLI::Range(1, 30));
  app.add_option("--handshake-timeout", o.handshakeTimeout, "Seconds a new connection has to say hello")->capture_default_str()->check(CLI::Range(0.2, 60.0));
  app.add_option("--reconnect-grace", o.reconnectGrace, "Seconds a dropped player may take the slot back")->capture_default_str()->check(CLI::Range(0.0, 600.0));
  std::string passwordFile;
  app.add_option("--password-file", passwordFile,
                 "Private match: joining needs the password on this file's first line (proven by challenge-response; "
                 "it never crosses the wire)")
      ->check(CLI::ExistingFile);
  app.add_option("--ban-file", o.banFile, "Refuse connections from the IPv4 addresses in this file (one per line, # comments); "
                                          "re-read on SIGHUP")
      ->check(CLI::ExistingFile);
  app.add_option("--replays", o.replayDir, "Write each match's replay into this folder (check one with sparring-bench replay --verify FILE)");
  app.add_option("--replay-keep", o.replayKeep, "Keep at most this many replays in --replays (the oldest go first)")->capture_default_str()->check(CLI::Range(1, 10000000));
  uint64_t replayMiB = o.replayMaxBytes >> 20;
  app.add_option("--replay-max-mib", replayMiB, "Keep at most this many MiB of replays in --replays")->capture_default_str()->check(CLI::Range(1, 100000000));
  app.add_option("--max-per-address", o.maxPeersPerHost, "Connections one IP address may hold (players, spectators and joining)")->capture_default_str()->check(CLI::Range(1, 1000));
  app.allow_config_extras(CLI::config_extras_mode::error);  // a misspelt key is an error, not ignored
  app.set_config("--config", "", "Read options from this file (KEY = VALUE lines, as deploy/sparring-server.conf); flags override it");
  app.add_flag("--quiet", quiet, "Log only results and problems");
  app.add_option("--status", statusOf,
                 "Do not serve: ask the server at HOST[:PORT] for its status (name, version, players, spectators, match "
                 "state), or every server on the local network with 'lan' (on --port); exit 1 if none answers");
  app.add_option("--status-timeout", statusSeconds, "With --status: seconds to wait for answers")->capture_default_str()->check(CLI::Range(0.1, 30.0));
  return runCommandLine(app, "sparring-server", [&] {
    app.parse(argc, argv);
    if (!statusOf.empty()) {
      const bool lan = statusOf == "lan";
      const net::HostPort to = lan ? net::HostPort{net::kBroadcastHost, o.port} : net::parseHostPort(statusOf, o.port);
      const auto found = net::queryServers(to, statusSeconds);
      for (const auto& f : found) std::printf("%s  %s  (%.0f ms)\n", f.address.c_str(), net::statusSummary(f.status).c_str(), f.pingMs);
      char within[32];
      std::snprintf(within, sizeof within, " within %g s", statusSeconds);
      if (found.empty())
        throw std::runtime_error("no server answered at " + (lan ? "port " + std::to_string(o.port) + " of the local network" : statusOf) + within);
      return;
    }
    o.replayMaxBytes = replayMiB << 20;
    if (!passwordFile.empty()) o.password = net::readPasswordFile(passwordFile);
    Content c = content.load();
    if (rounds) c.rules.rounds = rounds;
    if (roundSeconds > 0) c.rules.roundSeconds = roundSeconds;
    LogSink log = stderrLog("sparring-server");
    LogSink filtered = quiet ? LogSink([log](const std::string& l) {
      if (l.find(" over after ") != std::string::npos || l.find("refused") != std::string::npos ||
          l.find("dropping") != std::string::npos || l.find("replay") != std::string::npos || l.find("listening") != std::string::npos ||
          l.find("ban list") != std::string::npos)
        log(l);
    })
                             : log;
    MatchServer server(c, o, filtered);
    std::signal(SIGINT, onSignal);
    std::signal(SIGTERM, onSignal);
    std::signal(SIGHUP, onHangUp);
    const auto start = std::chrono::steady_clock::now();
    while (!g_stop && !server.finished()) {
      if (g_reload) {
        g_reload = 0;
        server.reloadBans();
      }
      server.update(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    server.shutdown();
    const net::ConnectionStats& s = server.connectionStats();
    log("shutting down after " + std::to_string(server.results().size()) + " match(es); dropped packets: " +
        std::to_string(s.malformed) + " malformed, " + std::to_string(s.outOfPlace + server.stats().unexpected) +
        " unexpected, " + std::to_string(s.rateLimited) + " over the rate limit; " + std::to_string(s.refused) +
        " refused (" + std::to_string(s.wrongPasswords + s.guessesRefused) + " wrong or throttled passwords, " +
        std::to_string(s.banned) + " banned, " + std::to_string(s.hostLimited) + " over the per-address limit), " +
        std::to_string(s.handshakeTimeouts + s.halfOpenDropped) + " timed out in the handshake");
  });
}
