#pragma once
// A networked player (or spectator): the client side of the protocol, headless, used
// by the game client and by bots.
//
// It resyncs to every server snapshot (the state arrives bit-exact, see
// MatchCore), predicts ahead from it to the tick it plans for (its own sent
// actions, the opponent's received plan), runs its own boxer's controller there and
// sends the action tagged with that tick, with the previous few as redundancy and its
// current plan. How far ahead it plans (the lead) adapts to what the server reports:
// each input should arrive inputDelayTicks before it is needed.
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "controllers/boxer_controller.h"
#include "game/content.h"
#include "game/match_core.h"
#include "game/net/net_common.h"
#include "game/net/wire_commands.h"
#include "net/client_handshake.h"
#include "net/transport.h"

namespace sparring {

// How the player predicts the opponent's targets between the newest snapshot and the
// tick it plans for (the state itself is the server's, so these targets are the whole
// prediction error). The opponent's newest plan starts at the tick that plan was made
// for, usually a few ticks past the snapshot: that gap is where the models differ.
enum class OpponentPrediction {
  Hold,   // the opponent keeps the snapshot's targets
  Plan,   // it keeps them until its newest plan starts, then follows that plan
  Plans,  // each tick follows the newest plan made at or before it: earlier snapshots' plans fill the gap
};
const char* opponentPredictionName(OpponentPrediction p);
// Every model by its name (hold, plan, plans): what command lines accept.
const std::map<std::string, OpponentPrediction>& opponentPredictionsByName();

struct NetPlayerOptions {
  std::string name = "player";
  net::Role role = net::Role::Player;
  uint64_t reconnectToken = 0;
  bool autoReady = true;               // say Ready in the lobby at once (bots)
  int redundancy = 4;                  // actions per input packet
  int threads = 1;                     // rollout threads of the controller
  std::string gameVersion = sparring::gameVersion();
  uint16_t protocol = net::kProtocolVersion;
  bool recordActions = false;          // keep every sent action (tests, replays)
  // Planning budget per tick as this fraction of the tick's wall time at the server's
  // game speed (0: keep the settings' budget). Interactive clients use a deadline.
  double deadlineFraction = 0;
  double reconnectSeconds = 15;        // after losing the connection, try to take the slot back this long (0: never)
  double connectSeconds = 20;          // keep trying to get in this long, then give up (status Disconnected, failure())
  // Nothing received for this long while a match runs (the server sends 30 snapshots
  // a second): the connection is lost, and a player tries to take its slot back. Short,
  // because the server holds the slot from when it noticed, which may be earlier.
  double silenceSeconds = 3;
  OpponentPrediction opponentPrediction = OpponentPrediction::Plans;
  std::string password;                // for a private server's challenge (empty: none to give)
  bool joinOpen = false;               // with a password, still join a server that asks for none
  int opponentPlanTicks = 0;           // follow a plan this many ticks past its start, then hold (0: its whole horizon)
  bool recordPredictions = false;      // keep the state predicted for every planned tick (benches: what a player sees)
};

// Decides the boxer's command for the tick being planned, from the predicted world.
using CommandSource = std::function<BoxerCommand(const World& predicted, int self, double tickSeconds)>;

// The per-tick samples keep the most recent kMaxSamples (ten minutes at 30 Hz): a client
// plays for hours.
struct NetPlayerStats {
  static constexpr size_t kMaxSamples = 30 * 60 * 10;
  // Appends, dropping the oldest quarter once full (amortized constant time).
  static void keep(std::vector<double>& samples, double x);
  long snapshots = 0, stale = 0, malformed = 0, divergences = 0, skippedTicks = 0, inputsSent = 0, reconnects = 0;
  long snapshotsMissed = 0;             // ticks whose snapshot never arrived (gaps in the received ticks)
  std::vector<double> inputLatency;     // s: sending tick T's action -> the first snapshot past T
  std::vector<double> predictionError;  // m: predicted vs authoritative body positions at the planned tick (the worst body)
  std::vector<double> ownError, opponentError;  // m: the same, over this player's and over the opponent's bodies
  std::vector<double> planSeconds;      // wall time of each controller tick
  std::vector<double> predictSeconds;   // wall time of each prediction from the newest snapshot to the planned tick
  int commitTicks = 0;                  // the plan commitment's ticks, as the link set them last (0: not following it)
  std::map<uint32_t, WorldState> predictions;  // recordPredictions: the state predicted for each planned tick
  // recordPredictions: the opponent's targets predicted for the tick just past its newest
  // plan, the first a model must guess (with the plan committed, the plan's own).
  std::map<uint32_t, std::vector<double>> opponentGuesses;
};

class NetPlayer {
 public:
  enum class Status { Idle, Connecting, Handshake, Lobby, Playing, Spectating, Reconnecting, Refused, Disconnected };

  // Plays with the content's scene, rules and controller settings (content.hash goes
  // in the Hello).
  NetPlayer(const Content& content, NetPlayerOptions options, LogSink log);
  ~NetPlayer();
  NetPlayer(const NetPlayer&) = delete;
  NetPlayer& operator=(const NetPlayer&) = delete;

  // Over UDP (ENet) to "host[:port]" (throws std::invalid_argument for a bad address),
  // or over any transport (a simulated link in tests).
  void connect(const std::string& address, double now);
  void connect(std::unique_ptr<net::ClientTransport> link, double now);
  void update(double now);
  void disconnect();
  void setReady(bool ready);
  void setCommandSource(CommandSource source) { source_ = std::move(source); }

  Status status() const { return status_; }
  int slot() const { return welcome_ ? welcome_->slot : -1; }
  uint64_t token() const { return welcome_ ? welcome_->token : 0; }
  const std::optional<net::Welcome>& welcome() const { return welcome_; }
  const net::LobbyStatus& lobby() const { return lobby_; }
  const std::optional<net::Snapshot>& snapshot() const { return snapshot_; }
  const std::optional<net::MatchOver>& matchOver() const { return over_; }
  net::Reason refusal() const { return refusal_; }
  // Why the player is Disconnected, for the user (empty while it is not).
  const std::string& failure() const { return failure_; }
  const std::string& refusalText() const { return refusalText_; }
  // The world as predicted for the tick being planned (what a player should see).
  const World& predicted() const { return predictor_.world(); }
  const BoxerController* controller() const { return controller_.get(); }
  int lead() const { return lead_; }
  // Ticks planned and sent so far (it grows by one for each), and the last one's tick:
  // predicted() is the world predicted for that tick.
  uint64_t ticksPlanned() const { return static_cast<uint64_t>(stats_.inputsSent); }
  uint32_t plannedTick() const { return plannedTick_; }
  double roundTripMs() const { return linkOpen() ? link_->roundTripMs(link_->server()) : 0; }
  uint64_t bytesSent() const { return link_ ? link_->bytesSent() : 0; }
  uint64_t bytesReceived() const { return link_ ? link_->bytesReceived() : 0; }
  const NetPlayerStats& stats() const { return stats_; }
  // Every action sent, by tick, per match (recordActions).
  const std::vector<std::map<uint32_t, std::vector<double>>>& sentLog() const { return sentLog_; }

 private:
  void onMessage(const net::Message& m, double now);
  void onSnapshot(const net::Snapshot& s, double now);
  void planNextTick(double now);
  void predictTo(uint32_t tick);
  // The opponent's plan that applies at `tick` under the chosen model (nullptr: hold).
  const std::pair<const uint32_t, TargetPlan>* opponentPlanAt(uint32_t tick) const;
  void recordPredictionError(const WorldState& predicted, const WorldState& truth);
  void followLinkWithCommitment(uint32_t tick);
  void rememberOpponentPlan(const net::Snapshot& s);
  void send(net::Channel ch, const net::Message& m);
  void openConnection();
  void closeLink();
  bool linkOpen() const;
  void connectionLost(uint32_t reasonData, double now);
  void startOver(const std::string& why, double secondsLeft);  // a fresh attempt, logged with why
  void giveUp(const std::string& why);
  std::string noAnswerText(double now) const;
  // Gives up on this server: a refusal of ours, told to the user as the server's would be.
  void refuseServer(net::Reason reason, const std::string& text);
  // Drops what planning kept of the ticks (sent inputs, predictions, opponent plans).
  void forgetPlanning();

  Content content_;
  ControllerOptions settings_;
  NetPlayerOptions options_;
  LogSink log_;
  CommandSource source_;
  MatchCore predictor_;                // the snapshot's state stepped ahead to the tick being planned
  net::Shape shape_;
  std::vector<double> oppLo_, oppHi_;
  std::unique_ptr<BoxerController> controller_;
  std::unique_ptr<net::ClientTransport> link_;
  net::ClientHandshake handshake_;
  double reconnectAt_ = -1, reconnectUntil_ = 0, connectUntil_ = 0;
  double attemptStartedAt_ = 0, lastUpdate_ = 0, lastHeard_ = 0;
  bool connected_ = false;             // the current attempt reached the transport's Connect
  int attempts_ = 0;
  double connectStartedAt_ = 0;
  std::string failure_;
  Status status_ = Status::Idle;
  std::optional<net::Welcome> welcome_;
  net::LobbyStatus lobby_;
  std::optional<net::Snapshot> snapshot_;
  std::optional<net::MatchOver> over_;
  uint16_t overMatch_ = 0;             // the match over_ is about
  uint16_t sentMatch_ = 0;             // the match sent_ is about
  uint16_t loggedMatch_ = 0;           // the match sentLog_.back() is about
  net::Reason refusal_ = net::Reason::None;
  std::string refusalText_;
  bool ready_ = false;
  // One connection attempt, the connect and the handshake: a second more than the
  // server gives a handshake (ConnectionOptions::handshakeTimeout).
  static constexpr double kAttemptSeconds = 6;
  static constexpr int kAdjustEvery = 5, kMaxLead = 60;
  static constexpr int kMaxPredictBeyondLead = 30;  // ticks a prediction may run past the newest snapshot, over the lead
  static constexpr int kFollowLinkMargin = 3;  // ticks the commitment covers past the lag
  int maxLead() const;  // late inputs from slow planning must not grow the lead forever
  int lead_ = 3;
  int snapshotsSinceAdjust_ = 0;
  int32_t minSlack_ = INT32_MAX;
  uint32_t leadSettledAfter_ = 0;
  bool clockValid_ = false;
  double lastPing_ = -1;
  double clockOffset_ = 0;  // server tick = now * ticksPerSecond() + clockOffset_
  double ticksPerSecond() const { return predictor_.tickHz() * (welcome_ ? welcome_->gameSpeed : 1.0); }
  uint32_t nextTick_ = 0;
  std::deque<int> recentLags_;  // ticks planned past the opponent's newest plan, lately
  uint32_t plannedTick_ = 0;
  bool planning_ = false;
  std::map<uint32_t, std::vector<double>> sent_;   // recent actions, for prediction and redundancy
  std::map<uint32_t, double> sentAt_;
  std::map<uint32_t, WorldState> predictedAt_;    // the state predicted for a planned tick
  std::map<uint32_t, TargetPlan> opponentPlans_;  // received opponent plans by the tick each was made for
  std::vector<std::map<uint32_t, std::vector<double>>> sentLog_;
  NetPlayerStats stats_;
};

const char* statusName(NetPlayer::Status s);

}  // namespace sparring
