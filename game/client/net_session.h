#pragma once
// A networked match as the client runs it: a NetPlayer (and, in Host mode, the
// MatchServer in-process: a listen server) serviced on a thread of its own, with
// what the render loop needs published under a lock. The boxer shown is the
// player's prediction for the tick being planned, so the own boxer answers at once;
// the opponent is corrected on every snapshot. No GL here.
#include <atomic>
#include <chrono>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "controllers/tick_clock.h"
#include "game/net/correction_smoother.h"
#include "game/client/client_session.h"
#include "game/net/match_server.h"
#include "game/net/net_player.h"

namespace sparring::client {

// The player as the client starts it: its name, rollout threads, auto-ready, opponent
// model and password (Host: the match is private with it) are the player's own options.
inline NetPlayerOptions clientPlayerOptions() {
  NetPlayerOptions o;
  o.name = "player";
  o.threads = 2;
  o.connectSeconds = 10;  // Join: keep trying to reach the server this long
  o.deadlineFraction = 0.6;  // the rest of the tick: prediction, the network, drawing
  return o;
}

struct NetSessionOptions {
  bool host = false;              // run the server here and join it
  uint16_t port = net::kDefaultPort;
  std::string address;            // Join: host[:port]
  double speed = 0.5;             // Host: the game speed
  bool spectate = false;          // Join: watch the match from a spectator seat
  double smoothingSeconds = kDefaultSmoothingSeconds;  // time constant of the drawn corrections' fade (0: draw the prediction as is)
  NetPlayerOptions player = clientPlayerOptions();
};

class NetSession : public ClientSession {
 public:
  // Throws std::exception with a readable message (port in use, bad address).
  NetSession(const Content& content, const NetSessionOptions& params);
  ~NetSession() override;

  // What every session shows (its score: the newest snapshot's, or the match's end),
  // and the network's own.
  struct View {
    SessionView shown;
    NetPlayer::Status status = NetPlayer::Status::Idle;
    int slot = -1;
    net::LobbyStatus lobby;
    std::string overText, serverName, refusal;
    std::string failure;        // why the connection ended (e.g. no server answers at ...)
    double roundTripMs = 0;
    int lead = 0;
    double snapshotLoss = 0;    // share of the server's ticks whose snapshot never arrived
    double correctionMm = -1;   // median over the last 30 planned ticks: prediction vs the server (-1: none yet)
    double smoothingMm = 0;     // largest offset the drawing adds to hide corrections, this tick
    // The opponent as drawn for a tick against the server's state of that tick, its worst
    // body: the median over the last 300 ticks whose snapshot arrived (-1: none yet).
    double seenErrorMm = -1;
    long seenSamples = 0;
    uint32_t tick = 0;          // of the newest snapshot
    long missedBySelf = 0;      // Host only: ticks the server held our action
    std::deque<std::string> log;
  };
  View view() const;
  SessionView sessionView() const override;
  void setReady(bool ready);
  uint16_t port() const { return port_; }
  bool hosting() const { return server_ != nullptr; }

 private:
  void loop();
  void addLog(const std::string& line);

  std::unique_ptr<MatchServer> server_;
  std::unique_ptr<NetPlayer> player_;
  uint16_t port_ = 0;
  double tickSeconds_ = 1.0 / kDefaultTickHz, speed_ = 1;
  std::optional<CorrectionSmoother> smoother_;  // the loop thread's; none: smoothing off
  std::unique_ptr<World> hitWorld_;              // the loop thread's: where a landed punch's glove was
  int lastLanded_[2] = {0, 0};
  double lastHealth_[2] = {0, 0};
  long hitSerial_ = 0;
  void noticeHits(const net::Snapshot& s, View& v);
  // What the player saw: the drawn state of each planned tick, until its snapshot comes.
  std::map<uint32_t, WorldState> drawn_;
  std::deque<double> seenErrors_;
  void compareDrawn(const net::Snapshot& s, View& v);
  std::atomic<bool> quit_{false};
  std::atomic<int> readyRequest_{-1};
  std::thread thread_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  mutable std::mutex mutex_;  // guards what follows
  View published_;
  std::chrono::steady_clock::time_point lastPublish_ = std::chrono::steady_clock::now();
};

}  // namespace sparring::client
