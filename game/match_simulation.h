#pragma once
// The authoritative match: the scene, punch tracking and the rules, advanced one
// control tick at a time from both boxers' targets. After every tick the state is
// quantized exactly as a snapshot carries it and the world continues from that, so
// the server, every client that restores a snapshot, and a local replay of the same
// targets all hold the same state bit for bit (within one build). The server and the
// replay in tests both run this class.
#include <memory>
#include <span>
#include <vector>

#include "engine/world.h"
#include "game/hit_tracker.h"
#include "game/match_rules.h"
#include "net/messages.h"

namespace sparring {

class MatchSimulation {
 public:
  MatchSimulation(const SceneDef& scene, const MatchRules& rules, double tickHz = 30);

  // Throws std::invalid_argument if the scene cannot be played over the network
  // (two boxers with the same number of DOFs).
  static net::Shape shapeOf(const World& world);

  // One control tick: the targets are clamped to the joint limits.
  const std::vector<Hit>& tick(std::span<const double> red, std::span<const double> blue);
  // Back to the start of a fresh match.
  void rematch();

  uint32_t tickCount() const { return ticks_; }
  double tickSeconds() const { return 1.0 / tickHz_; }
  const World& world() const { return *world_; }
  const Match& match() const { return match_; }
  const WorldState& state() const { return state_; }  // quantized, as sent
  uint64_t checksum() const { return checksum_; }
  const net::Shape& shape() const { return shape_; }
  net::MatchStatus status() const;

 private:
  void settle();

  std::unique_ptr<World> world_;
  WorldState initial_;
  HitTracker hits_;
  Match match_;
  double tickHz_;
  int stepsPerTick_;
  net::Shape shape_;
  uint32_t ticks_ = 0;
  WorldState state_;
  uint64_t checksum_ = 0;
  std::vector<Hit> landed_;
};

}  // namespace sparring
