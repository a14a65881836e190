#pragma once
// What the client's frame loop needs of a match, whether practice against the AI
// (PracticeSession) or networked play (NetSession): the human's command in, what to draw
// out. Both run the simulation on a thread of their own; these calls are thread-safe.
#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <mutex>
#include <vector>

#include "controllers/boxer_command.h"
#include "engine/world_state.h"
#include "game/client/hit_feedback.h"
#include "net/messages.h"

namespace sparring::client {

// The latest command and every change to it (for reports), behind a lock: the render
// thread writes, the simulation thread reads.
class CommandInbox {
 public:
  void set(const BoxerCommand& c);
  BoxerCommand latest() const;
  std::vector<BoxerCommand> received() const;

 private:
  mutable std::mutex mutex_;
  BoxerCommand latest_;
  std::vector<BoxerCommand> received_;
};

struct SessionView {
  WorldState previous, current;    // the last two published states ...
  double alpha = 1;                // ... and how far between them to draw
  bool haveState = false;
  int self = 0;                    // the boxer the human drives
  net::MatchStatus score;          // health, punches landed, round, clock, outcome, winner (-1: none)
  bool over = false;
  std::vector<Eigen::Vector3d> path;  // the commanded hand's predicted path, where known
  std::vector<HitMark> hits;       // the last few punches that landed (HitFeedback takes the new ones)
};

class ClientSession {
 public:
  virtual ~ClientSession() = default;
  void setHumanCommand(const BoxerCommand& c) { commands_.set(c); }
  BoxerCommand humanCommand() const { return commands_.latest(); }
  std::vector<BoxerCommand> commandsReceived() const { return commands_.received(); }
  virtual SessionView sessionView() const = 0;

 protected:
  // How far to draw between the last tick's state and the next: the wall time since the
  // last tick at this game speed, in ticks, at most 1.
  static double tickFraction(std::chrono::steady_clock::time_point lastTick, double speed, double tickSeconds) {
    const double since = std::chrono::duration<double>(std::chrono::steady_clock::now() - lastTick).count();
    return std::clamp(since * speed / tickSeconds, 0.0, 1.0);
  }

  CommandInbox commands_;
};

}  // namespace sparring::client
