// sparring-server: the headless dedicated server. Hosts one match for two players
// plus spectators; logs joins, leaves and results; runs until interrupted (or for
// --matches matches).
#include <CLI/CLI.hpp>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <thread>

#include "cli/cli_main.h"
#include "game/apps/server_options.h"
#include "net/status_query.h"

namespace {
volatile std::sig_atomic_t g_stop = 0, g_reload = 0;
void onSignal(int) { g_stop = 1; }
void onHangUp(int) { g_reload = 1; }
}  // namespace

int main(int argc, char** argv) {
  using namespace sparring;
  CLI::App app{"sparring-server: hosts a Sparring match for two players and spectators on a UDP port"};
  ServerCommand command;
  declareServerOptions(app, command);
  ServerOptions& o = command.server;
  return runCommandLine(app, "sparring-server", [&] {
    app.parse(argc, argv);
    if (!command.statusOf.empty()) {
      const std::string& statusOf = command.statusOf;
      const double statusSeconds = command.statusSeconds;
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
    o.replayMaxBytes = command.replayMiB << 20;
    if (!command.passwordFile.empty()) o.password = net::readPasswordFile(command.passwordFile);
    Content c = command.content.load();
    if (command.rounds) c.rules.rounds = command.rounds;
    if (command.roundSeconds > 0) c.rules.roundSeconds = command.roundSeconds;
    LogSink log = stderrLog("sparring-server");
    LogSink filtered = command.quiet ? LogSink([log](const std::string& l) {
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
        std::to_string(s.handshakeTimeouts + s.halfOpenDropped) + " timed out in the handshake, " +
        std::to_string(s.connectsHeldOff) + " connects held off the slots kept for returning players");
  });
}
