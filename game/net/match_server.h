#pragma once
// The authoritative server for one match between two players, plus spectators.
//
// Lobby until both players are ready; then the rules' ticks per simulated second, paced
// by the game speed: each tick applies both players' actions for that tick (a missing
// one is replaced by holding the player's last targets), steps the MatchCore
// and sends every peer a snapshot. After the match, back to the lobby for a rematch.
//
// Everything from the network is hostile: packets are decoded with bounds checks,
// dropped and counted when malformed, out of place, stale or too far in the future;
// peers that do not finish the game handshake within the timeout are dropped (also
// ENet-level half-open connects, which otherwise hold a slot for ~30 s); each peer
// has a packet rate limit. A player who drops out mid-match may reconnect to the
// slot with its token within a grace period; after that the match is forfeited.
//
// Time is passed in (seconds of any monotonic clock); update() never blocks. The game
// logic speaks to a net::ServerTransport: ENet over UDP by default, or an in-process
// simulated link (virtual time, deterministic) in tests and benches.
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "game/content.h"
#include "game/match_core.h"
#include "game/replay.h"
#include "game/net/ban_list.h"
#include "game/net/net_common.h"
#include "net/join_password.h"
#include "net/transport.h"

namespace sparring {

struct ServerOptions {
  std::string bindAddress;
  uint16_t port = net::kDefaultPort;   // 0: any free port
  std::string name = "sparring";
  double gameSpeed = 1.0;              // simulated seconds per wall second
  int maxSpectators = 8;
  int inputDelayTicks = 2;             // the margin clients aim their inputs ahead by
  double handshakeTimeout = 2.0;       // s
  double reconnectGrace = 15.0;        // s
  double packetsPerSecond = 150;       // per peer; clients send ~31
  double overDuration = 2.0;           // s between the end of a match and the lobby
  double countdown = 1.0;              // s between the start and the first tick: clients fill their input queues
  int matches = 0;                     // stop after this many matches (0: serve forever)
  bool recordTicks = false;            // keep every applied action (tests)
  std::string replayDir;               // write each match's replay here (game/replay.h); empty: none
  std::string password;                // joining needs it (net/join_password.h); empty: an open server
  std::string banFile;                 // addresses refused at connect (ban_list.h); empty: none
};

struct ServerStats {
  long packets = 0, malformed = 0, unexpected = 0, rateLimited = 0;
  long inputsStale = 0, inputsFuture = 0, inputsDuplicate = 0, inputsConflicting = 0;
  long handshakeTimeouts = 0, halfOpenDropped = 0, refused = 0, kicked = 0;
  long wrongPasswords = 0, banned = 0;
  long ticks = 0, snapshotsSent = 0, snapshotBytes = 0;
  long missingInputs[2] = {0, 0};      // ticks a player's action was replaced
  std::vector<double> tickCpuSeconds;  // per simulated tick (simulation + snapshot encoding)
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
  long statusQueriesRefused() const { return transport_ ? transport_->statusQueriesRefused() : 0; }
  const ServerStats& stats() const { return stats_; }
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
  struct Peer {
    enum class State { Handshake, Player, Spectator } state = State::Handshake;
    double connectedAt = 0;
    int slot = -1;
    std::string address, name;
    double tokens = 0, lastRefill = 0;  // rate limit bucket
    long dropped = 0, malformed = 0;
    std::optional<net::Hello> challenged;  // a private server's Hello waiting for its Answer
    uint64_t nonce = 0;                    // of that challenge
    bool provedPassword = false;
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
    uint32_t newestInput = 0;
    int32_t slack = 0;
  };

  void service(double now);
  void onConnect(net::PeerId p, double now);
  void onDisconnect(net::PeerId p, double now);
  void onPacket(net::PeerId p, std::span<const uint8_t> bytes, double now);
  void onHello(net::PeerId p, Peer& peer, const net::Hello& hello, double now);
  void onAnswer(net::PeerId p, Peer& peer, const net::Answer& answer, double now);
  void onInput(Slot& slot, const net::Input& input);
  void refuse(net::PeerId p, net::Reason reason, const std::string& text);
  void kick(net::PeerId p, net::Reason reason, const std::string& why);
  void dropStalePeers(double now);
  void startMatch(double now);
  void runTicks(double now);
  void simulateTick();
  void endMatch(double now, bool forfeit, int forfeitWinner);
  void broadcastLobby();
  void broadcastSnapshot();
  void send(net::PeerId p, net::Channel ch, const net::Message& m);
  std::string who(net::PeerId p) const;

  ServerOptions options_;
  LogSink log_;
  uint64_t contentHash_;
  MatchCore core_;
  std::unique_ptr<net::ServerTransport> transport_;
  std::map<net::PeerId, Peer> peers_;  // ordered, so that broadcasts go out in one order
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
  uint64_t tokenSeed_;
  std::optional<net::PasswordKey> passwordKey_;
  BanList bans_;
  // Wrong passwords per address: after each, the address waits twice as long (to 30 s).
  struct WrongTries { int count = 0; double until = 0; };
  std::map<std::string, WrongTries> wrongTries_;
};

}  // namespace sparring
