#pragma once
// A practice match as the client runs it: the human commands red, the AI commander
// blue; ticks are paced by wall time at the chosen game speed, and each controller's
// per-tick deadline follows the wall time a tick gets. No GL here.
#include <deque>
#include <memory>
#include <vector>

#include "game/ai_commander.h"
#include "game/local_match.h"
#include "game/match_rules.h"

namespace sparring::client {

constexpr double kSpeeds[] = {0.12, 0.16, 0.2, 0.5, 1.0};

class GameSession {
 public:
  GameSession(const SceneDef& scene, const ControllerSettings& settings, const MatchRules& rules, double difficulty,
              int threads);

  // Advance by wall seconds; runs the ticks that are due (at most 2, so a slow
  // machine slows the game instead of spiralling). Returns the ticks run.
  int update(double wallSeconds);
  void setSpeed(double speed) { speed_ = speed; }
  double speed() const { return speed_; }
  void setPaused(bool p) { paused_ = p; }
  bool paused() const { return paused_; }
  void restart();  // rematch from the opening state

  void setHumanCommand(const BoxerCommand& c);
  const BoxerCommand& humanCommand() const { return local_.controller(kHuman).command(); }
  const std::vector<BoxerCommand>& commandsReceived() const { return received_; }

  // For rendering: the last two tick states and how far between them we are.
  const WorldState& previousState() const { return previous_; }
  const WorldState& currentState() const { return current_; }
  double alpha() const { return alpha_; }
  const World& world() { return local_.world(); }
  const Match& match() const { return match_; }
  BoxerController& controller(int c) { return local_.controller(c); }
  const std::vector<Eigen::Vector3d>& predictedHandPath() const { return path_; }

  // Debug history (one entry per tick).
  struct TickRecord {
    int evaluations;
    double bestCost, ms;
    CostTerms terms;
    bool starved;
  };
  const std::deque<TickRecord>& history() const { return history_; }
  bool starved() const { return !history_.empty() && history_.back().starved; }
  long ticks() const { return ticks_; }
  int punchesLanded(int c) const { return match_.punchesLanded(c); }

  static constexpr int kHuman = 0, kAi = 1;

 private:
  void tick();

  LocalMatch local_;
  Match match_;
  AiCommander ai_;
  ControllerSettings settings_;
  WorldState opening_, previous_, current_;
  double speed_ = 0.5, accumulator_ = 0, alpha_ = 1;
  bool paused_ = false;
  long ticks_ = 0;
  std::vector<BoxerCommand> received_;
  std::vector<Eigen::Vector3d> path_;
  std::deque<TickRecord> history_;
};

}  // namespace sparring::client
