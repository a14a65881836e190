#pragma once
// A whole networked match in one process: the server and two bot players (AI
// commander + controller). Over real UDP on loopback (for an impaired link through a
// LinkProxy), each bot on a thread of its own and all in wall time; or over the
// in-process simulated network in virtual time, on one thread, where the same setup
// gives the same match bit for bit and a match runs as fast as the bots can plan.
// The tests and `sparring-bench netmatch` share it.
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "game/commander.h"
#include "game/net/match_server.h"
#include "game/net/net_player.h"
#include "net/link_proxy.h"
#include "net/sim_transport.h"

namespace sparring {

struct NetMatchOptions {
  ContentFiles files;
  std::string assets = assetDir();
  net::LinkProfile link;            // "perfect": the bots talk to the server directly
  enum class Transport { Udp, Simulated } transport = Transport::Udp;
  uint64_t seed = 1;
  int evaluations = 8;              // per controller tick, each bot
  int population = 0;               // CMA-ES population of the bots (0: the settings'); one generation is the least a tick runs
  double speed = 1.0;
  int rounds = 1;
  double roundSeconds = 5;
  double difficulty = 0.8;
  CommanderKind commander = CommanderKind::Ai;  // what commands the bots' boxers
  // The bots' plan commitment (empty: the controller settings').
  std::optional<CommitmentOptions> commitment;
  // The bots' player options: the opponent model and its settings (name and recording are the runner's).
  NetPlayerOptions bots;
  int inputDelayTicks = ServerOptions{}.inputDelayTicks;  // the server's margin for inputs
  double opponentPlanSeconds = -1;  // how long the bots' rollouts follow the opponent's plan (< 0: the settings')
  double timeoutSeconds = 120;      // of the match's clock (wall or virtual)
  std::string replayDir;            // the server writes the match's replay here (empty: none)
  std::function<void(double now)> everyLoop;  // extra work per loop (e.g. a flood; UDP only)
};

struct NetMatchReport {
  bool completed = false;
  std::string failure;
  MatchResult result;
  ServerStats server;
  NetPlayerStats players[2];
  std::vector<AppliedTick> applied;
  std::vector<std::string> replays;  // files the server wrote
  std::map<uint32_t, std::vector<double>> sent[2];  // the match's actions, as each bot sent them
  uint32_t lastSnapshotTick[2] = {0, 0};
  uint64_t lastSnapshotChecksum[2] = {0, 0};
  uint64_t bytesSent[2] = {0, 0}, bytesReceived[2] = {0, 0};
  int lead[2] = {0, 0};
  double roundTripMs[2] = {0, 0};
  double wallSeconds = 0;           // of the match's clock
  net::LinkStats link;
  MatchRules rules;
};

NetMatchReport runNetMatch(const NetMatchOptions& setup, const LogSink& log);

// The match replayed without a network: the actions each bot sent (held targets where
// the server had none in time) through a fresh MatchCore. Returns its result.
MatchResult replayLocally(const NetMatchOptions& setup, const NetMatchReport& report);

// The server's state at every tick of the match (index: the tick, 0 the opening), from
// the targets it applied; throws std::runtime_error if they do not reproduce its checksums.
std::vector<WorldState> serverStates(const NetMatchOptions& setup, const NetMatchReport& report);

}  // namespace sparring
