#pragma once
// Two boxers with their controllers in one process over one MatchCore: both plan
// from the same state (each knowing the other's previous plan), their actions are
// applied and the core advances one control tick under the match rules. The headless
// core of practice matches, the AI-vs-AI match and the controller scenarios.
#include <memory>
#include <vector>

#include "controllers/boxer_controller.h"
#include "game/match_core.h"

namespace sparring {

class OfflineMatch {
 public:
  // The controllers plan at the rules' tick rate and for the rules' damage rule,
  // whatever their settings say.
  OfflineMatch(const SceneDef& scene, const MatchRules& rules, const ControllerOptions& red,
             const ControllerOptions& blue, int threads = 1, Quantization quantization = Quantization::Off);

  World& world() { return core_.world(); }
  const MatchCore& core() const { return core_; }
  const Referee& referee() const { return core_.referee(); }
  BoxerController& controller(int c) { return *controllers_[c]; }
  const BoxerController& controller(int c) const { return *controllers_[c]; }
  void setCommand(int c, const BoxerCommand& command) { controllers_[c]->setCommand(command); }
  // Passive boxers hold their current targets instead of planning.
  void setPassive(int c, bool passive) { passive_[c] = passive; }

  // Rewind to a state of this scene: plans and punch tracking start over, the score stays.
  void restore(const WorldState& state);
  // A fresh match from this state (also the opening of later rematches).
  void restart(const WorldState& opening);
  // Set the score and clock (a practice match re-entered from a replay goes on from them).
  void setScore(const net::MatchStatus& score) { core_.restore(core_.state(), core_.tickCount(), score); }

  // One control tick; returns the punches that landed during it.
  const std::vector<Hit>& tick();
  // The targets the last tick applied per boxer (empty: a passive boxer held its own),
  // what a replay records.
  const std::vector<double>& lastActions(int c) const { return actions_[c]; }
  const HitTracker& hits() const { return core_.hits(); }
  long ticks() const { return core_.tickCount(); }
  double tickSeconds() const { return core_.tickSeconds(); }

 private:
  MatchCore core_;
  std::unique_ptr<BoxerController> controllers_[2];
  bool passive_[2] = {false, false};
  std::vector<double> actions_[2];
};

// Settings planned with under these rules: their tick rate and damage rule.
ControllerOptions underRules(ControllerOptions settings, const MatchRules& rules);

}  // namespace sparring
