#pragma once
// A practice match as the client runs it: the human commands red, the AI commander
// blue; ticks are paced by wall time at the chosen game speed, and each controller's
// per-tick deadline follows the wall time a tick gets. No GL here.
//
// Two ways to run it: update() from the render loop (lockstep, for scripted runs), or
// start() a simulation thread, so that planning never blocks drawing. Either way the
// render side reads only published copies (states, match, path, history) through the
// accessors below, which lock; the live World stays with the simulation.
#include <atomic>
#include <chrono>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "controllers/tick_clock.h"
#include "game/ai_commander.h"
#include "game/client/client_session.h"
#include "game/content.h"
#include "game/offline_match.h"
#include "game/match_rules.h"
#include "game/replay.h"

namespace sparring::client {

constexpr double kSpeeds[] = {0.12, 0.16, 0.2, 0.5, 1.0};

class PracticeSession : public ClientSession {
 public:
  PracticeSession(const Content& content, double difficulty, int threads);

  // Advance by wall seconds; runs the ticks that are due (at most 2, so a slow
  // machine slows the game instead of spiralling). Returns the ticks run.
  int update(double wallSeconds);
  void start();  // simulate on a thread of its own from now on
  ~PracticeSession() override;
  void setSpeed(double speed) { speed_ = speed; }
  double speed() const { return speed_; }
  void setPaused(bool p) { paused_ = p; }
  bool paused() const { return paused_; }
  void restart();  // rematch from the opening state (applied before the next tick)
  // A practice match from this state instead (re-entering a replay), applied before the next tick.
  void restartFrom(const WorldState& state, const net::MatchStatus& score);
  // The match so far as a replay (recorded since the last restart).
  Replay replay() const;
  // Where finished practice matches go (the newest kept; empty: nowhere).
  void setAutosave(const std::string& folder, int keep) {
    std::lock_guard lock(replayMutex_);
    autosaveDir_ = folder, autosaveKeep_ = keep;
  }

  // Published for rendering: what every session shows, and the practice match's own.
  struct View {
    SessionView shown;
    Referee referee{MatchRules{}};
    bool starved = false;
  };
  View view() const;
  SessionView sessionView() const override;
  const SceneDef& scene() const { return scene_; }
  // Live tuning from the debug panel, applied before the next tick.
  ControllerOptions humanSettings() const;
  void setHumanSettings(const ControllerOptions& s);
  int ticksPerHorizon() const { return ticksPerHorizon_; }

  // Debug history (one entry per tick).
  struct TickRecord {
    int evaluations;
    double bestCost, ms;
    CostTerms terms;
    bool starved;
  };
  std::deque<TickRecord> history() const;
  long ticks() const { return ticks_; }

  static constexpr int kHuman = 0, kAi = 1;

 private:
  void tick();
  void applyPending();
  void loop();
  void autosave();  // replayMutex_ held

  SceneDef scene_;
  OfflineMatch local_;
  AiCommander ai_;
  ControllerOptions settings_;
  WorldState opening_;
  std::atomic<double> speed_{0.5};
  std::atomic<bool> paused_{false}, quit_{false}, restartPending_{false};
  std::atomic<long> ticks_{0};
  double accumulator_ = 0;
  int ticksPerHorizon_ = 18;
  double tickSeconds_ = 1.0 / kDefaultTickHz;  // fixed at construction: read by both threads
  std::thread thread_;
  mutable std::mutex mutex_;  // guards what follows
  std::chrono::steady_clock::time_point lastTick_;
  bool settingsPending_ = false;
  ControllerOptions pendingSettings_;
  std::deque<TickRecord> history_;
  SessionView shown_;  // its score and outcome are filled from published_ on reading
  long hitSerial_ = 0;
  Referee published_{MatchRules{}};
  std::optional<WorldState> restartFrom_;  // a re-entered replay's state and score, taken by the next restart
  net::MatchStatus restartScore_;

  mutable std::mutex replayMutex_;  // guards the recorder and the autosave settings
  uint64_t contentHash_ = 0;
  ReplayRecorder recorder_;
  std::string autosaveDir_;
  int autosaveKeep_ = 5;
};

}  // namespace sparring::client
