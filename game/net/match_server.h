#pragma once
// The authoritative server for one match between two players, plus spectators.
//
// Lobby until both players are ready; then the rules' ticks per simulated second, paced
// by the game speed: each tick applies both players' actions for that tick (a missing
// one is replaced by holding the player's last targets), steps the MatchCore
// and sends every peer a snapshot. After the match, back to the lobby for a rematch.
//
// Who may talk to it is net::ServerConnections' business (the handshake, password
// proofs, bans, per-host and per-peer limits): this class is the game's state machine,
// fed (peer, message, now) for peers that joined. Game messages are still checked:
// out of place, stale or too far in the future, they are dropped and counted. A player
// who drops out mid-match may reconnect to the slot with its token within a grace
// period; after that the match is forfeited.
//
// Time is passed in (seconds of any monotonic clock); update() never blocks. The
// connections run over a net::ServerTransport: ENet over UDP by default, or an
// in-process simulated link (virtual time, deterministic) in tests and benches.
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "game/content.h"
#include "game/match_core.h"
#include "game/replay.h"
#include "game/net/net_common.h"
#include "net/join_password.h"
#include "net/server_connections.h"
#include "net/transport.h"

namespace sparring {

struct ServerOptions {
  std::string bindAddress;
  uint16_t port = net::kDefaultPort;   // 0: any free port
  std::string name = "sparring";
  double gameSpeed = 1.0;              // simulated seconds per wall second
  int maxSpectators = 8;
  int inputDelayTicks = 2;             // the margin clients aim their inputs ahead by
  double handshakeTimeout = 5.0;       // s: three legs (Hello, Challenge, Answer), each retried on a lossy link
  double reconnectGrace = 15.0;        // s
  double lobbyTimeout = 60.0;          // s a seated player may stay not ready while the opponent is (0: for ever)
  double packetsPerSecond = 150;       // per peer; clients send ~31
  double overDuration = 2.0;           // s between the end of a match and the lobby
  double countdown = 1.0;              // s between the start and the first tick: clients fill their input queues
  int matches = 0;                     // stop after this many matches (0: serve forever)
  bool recordTicks = false;            // keep every applied action (tests)
  std::string replayDir;               // write each match's replay here (game/replay.h); empty: none
  std::string password;                // joining needs it (net/join_password.h); empty: an open server
  // Instead of `password`, one derived already: the fuzzer and tests, which cannot spend
  // Argon2id's tenth of a second and 64 MiB on every server they make.
  std::optional<net::JoinSecret> joinSecret;
  std::string banFile;                 // addresses refused at connect (net/ban_list.h); empty: none
  int maxPeersPerHost = 4;             // connections from one IP address: both seats and two spectators at most
  // Replays kept in replayDir (the oldest go first): at most this many files and bytes.
  int replayKeep = 500;
  uint64_t replayMaxBytes = 2ull << 30;
};

// The game's counts; what the connections refused or dropped is in net::ConnectionStats.
struct ServerStats {
  static constexpr size_t kTickCpuSamples = 9000;  // 5 min at 30 Hz: a server that runs for days stays this size
  long unexpected = 0;                 // messages a joined peer may not send now
  long inputsStale = 0, inputsFuture = 0, inputsDuplicate = 0, inputsConflicting = 0;
  long readyRepeats = 0;               // Ready messages that changed nothing
  long readyTogglesIgnored = 0;        // changes past a player's budget (kReadyBurst, then one per kReadySeconds)
  long ticks = 0, snapshotsSent = 0, snapshotBytes = 0;
  long missingInputs[2] = {0, 0};      // ticks a player's action was replaced
  // CPU seconds per simulated tick (simulation + snapshot encoding): the latest
  // kTickCpuSamples ticks, in no particular order.
  std::vector<double> tickCpuSeconds;
  void addTickCpu(double seconds);
  size_t tickCpuNext = 0;              // where addTickCpu writes once the samples are full
};

// What the server applied at one tick (recordTicks).
struct AppliedTick {
  uint32_t tick = 0;
  bool own[2] = {false, false};        // the player's action (else: held targets)
  std::vector<double> targets[2];
  uint64_t checksum = 0;               // of the state after the tick
};

struct MatchResult {
  MatchOutcome outcome = MatchOutcome::Running;
  int winner = -1;
  bool forfeit = false;
  double health[2] = {0, 0};
  int landed[2] = {0, 0};
  uint32_t ticks = 0;
  uint64_t finalChecksum = 0;
  std::string abandoned;  // why the match ended without a result; empty if it has one
};

class MatchServer {
 public:
  // Plays the content as given (the caller may have changed its rules, e.g. the rounds).
  // transport: null listens on options.bindAddress:options.port over UDP (ENet).
  MatchServer(const Content& content, ServerOptions options, LogSink log,
              std::unique_ptr<net::ServerTransport> transport = nullptr);
  ~MatchServer();
  MatchServer(const MatchServer&) = delete;
  MatchServer& operator=(const MatchServer&) = delete;

  uint16_t port() const;
  void update(double now);
  // Tell every peer, flush, close (the destructor also does this).
  void shutdown();

  // The last of options.matches is over and its result reached every connected peer
  // (acknowledged), or kResultDeliverySeconds passed trying.
  bool finished() const;
  static constexpr double kResultDeliverySeconds = 5;
  net::Phase phase() const { return phase_; }
  // What a status query is answered with (net/status_query.h).
  net::ServerStatus status() const;
  long statusQueriesRefused() const { return connections_ ? connections_->statusQueriesRefused() : 0; }
  const ServerStats& stats() const { return stats_; }
  const net::ConnectionStats& connectionStats() const { return connectionStats_; }
  const MatchCore& core() const { return core_; }
  const std::vector<MatchResult>& results() const { return results_; }
  const std::vector<AppliedTick>& applied() const { return applied_; }
  const std::vector<std::string>& replaysWritten() const { return replaysWritten_; }
  int playersConnected() const;
  int spectators() const;
  // Re-reads options.banFile (on SIGHUP) and drops connected peers it now bans. A bad
  // file is logged and the old list kept; false then.
  bool reloadBans();

 private:
  void writeReplay(bool forfeit);
  // A peer that joined (the handshake is the connections' business).
  struct Peer {
    enum class State { Player, Spectator } state = State::Spectator;
    int slot = -1;
    std::string address, name;
    bool wantsSeat = false;  // a spectator who asked for a player's seat
    uint64_t arrival = 0;    // order of joining: who waited longest sits down first
  };
  struct Slot {
    bool occupied = false;
    net::PeerId peer = 0;                // 0 while disconnected
    uint64_t token = 0;
    std::string name;
    bool ready = false;
    double disconnectedAt = 0;
    std::map<uint32_t, std::vector<double>> inputs;  // received, not yet applied
    std::vector<double> held;            // the targets applied last
    net::PlanWire plan;
    net::CommandWire command;  // the one its newest plan was made for
    uint32_t newestInput = 0;
    int32_t slack = 0;
    // Ready changes: each is logged and broadcast, so they draw on a budget of their own.
    double readyTokens = kReadyBurst, readyRefilledAt = 0;
    long readyIgnored = 0;  // since the last change that was taken
    double idleSince = -1;  // not ready while the opponent is, since then (-1: not idle)
  };
  static constexpr double kReadyBurst = 4, kReadySeconds = 2;

  void service(double now);
  void onJoined(net::PeerId p, const net::Hello& hello);
  void onLeft(net::PeerId p, double now);
  void onMessage(net::PeerId p, const net::Message& message, double now);
  void onInput(Slot& slot, const net::Input& input);
  // In the lobby, a free seat goes to the spectator who asked for one and waited longest.
  void seatWaitingPlayers();
  net::Welcome welcomeFor(int slot) const;
  void forfeitAbsentPlayers(double now);
  void dismissIdlePlayers(double now);
  void startMatch(double now);
  void runTicks(double now);
  void simulateTick();
  // abandoned: why the match cannot go on (its state stopped encoding): no result.
  void endMatch(double now, bool forfeit, int forfeitWinner, const std::string& abandoned = {});
  void broadcastLobby();
  void broadcastSnapshot();
  void send(net::PeerId p, net::Channel ch, const net::Message& m);
  std::string who(net::PeerId p) const;

  ServerOptions options_;
  uint64_t arrivals_ = 0;
  const uint64_t serverRun_ = net::randomToken();  // Welcome::serverRun
  bool privateMatch_ = false;
  LogSink log_;
  uint64_t contentHash_;
  MatchCore core_;
  std::unique_ptr<net::ServerConnections> connections_;
  net::ConnectionStats connectionStats_;  // kept after shutdown
  std::map<net::PeerId, Peer> peers_;  // joined peers, ordered so that broadcasts go out in one order
  Slot slots_[2];
  net::Phase phase_ = net::Phase::Lobby;
  double nextTickAt_ = 0, overUntil_ = 0, lastNow_ = 0, startAt_ = 0, endedAt_ = 0;
  std::vector<MatchResult> results_;
  std::optional<net::MatchOver> lastOver_;  // for a player who reconnects just after the end
  uint64_t lastMatchTokens_[2] = {0, 0};
  std::vector<AppliedTick> applied_;
  ReplayRecorder replay_;
  std::vector<std::string> replaysWritten_;
  ServerStats stats_;
};

}  // namespace sparring
