#pragma once
// Two boxers with their controllers in one process, stepped tick by tick: both plan
// from the same state (each knowing the other's previous plan), their actions are
// applied and the scene advances one control tick. The headless core of practice
// matches and of the duel benchmark.
#include <memory>
#include <vector>

#include "controllers/boxer_controller.h"
#include "game/hit_tracker.h"

namespace sparring {

class LocalMatch {
 public:
  LocalMatch(const SceneDef& scene, const ControllerSettings& red, const ControllerSettings& blue, int threads = 1);

  World& world() { return *world_; }
  BoxerController& controller(int c) { return *controllers_[c]; }
  const BoxerController& controller(int c) const { return *controllers_[c]; }
  void setCommand(int c, const BoxerCommand& command) { controllers_[c]->setCommand(command); }
  // Passive boxers hold their current targets instead of planning.
  void setPassive(int c, bool passive) { passive_[c] = passive; }

  // Rewind to a state of this scene: plans and punch tracking start over.
  void restore(const WorldState& state);

  // One control tick; returns the punches that landed during it.
  const std::vector<Hit>& tick();
  const HitTracker& hits() const { return *hits_; }
  long ticks() const { return ticks_; }
  double tickSeconds() const { return controllers_[0]->tickSeconds(); }

 private:
  std::unique_ptr<World> world_;
  std::unique_ptr<BoxerController> controllers_[2];
  std::unique_ptr<HitTracker> hits_;
  bool passive_[2] = {false, false};
  std::vector<Hit> landed_;
  long ticks_ = 0;
  int stepsPerTick_ = 2;
};

}  // namespace sparring
