#pragma once
// A stand-in for a person at the mouse, for benches: one hand at a time is dragged along
// a smooth path (the cursor speeds at 0.5-2 m/s toward a waypoint that changes every
// 0.5-2 s), so the command moves every tick, as a held button's does; a drag ends in a
// jab (a flick up: a punch at the head, held kJabSeconds) when the opponent is in reach,
// or in a release, and after a short pause the next drag starts at a hand. Unlike the AI
// commander's, its targets never jump while a drag lasts. Seeded.
#include <random>

#include "game/commander.h"

namespace sparring {

class DragCommander : public Commander {
 public:
  // The cursor's speed bounds (m/s) and a waypoint's lifetime bounds (s).
  static constexpr double kMinSpeed = 0.5, kMaxSpeed = 2.0;
  static constexpr double kMinRetarget = 0.5, kMaxRetarget = 2.0;

  DragCommander(int self, uint64_t seed);

  BoxerCommand decide(const World& world, double tickSeconds) override;
  const BoxerCommand& current() const { return command_; }

 private:
  enum class Phase { Pause, Drag, Jab };
  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng_); }
  Eigen::Vector3d waypoint(const World& world);  // a reachable point for hand_, in the world
  void startDrag(const World& world);
  void endDrag(const World& world);

  int self_, opponent_;
  std::mt19937_64 rng_;
  BoxerCommand command_;
  Phase phase_ = Phase::Pause;
  double phaseLeft_ = 0.3;          // s until the pause, the jab or the drag ends
  int hand_ = 0;
  Eigen::Vector3d cursor_{0, 0, 0}, velocity_{0, 0, 0}, waypoint_{0, 0, 0};
  double speed_ = 1, retargetLeft_ = 0;
};

}  // namespace sparring
