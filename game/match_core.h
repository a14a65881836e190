#pragma once
// The one place a match advances: the scene's world, punch tracking and the match
// rules, one control tick at a time from both boxers' targets. Practice matches, the
// server, a client's prediction, replays and the benches all step through it, so
// "a tick" means one thing everywhere: targets in, steps per tick x (physics step,
// punch tracking, damage), the round clock, the tick count.
//
// With quantization on, the state after every tick is quantized exactly as a
// snapshot carries it and the world continues from that, so the server, every client
// that restores a snapshot and a local replay of the same targets hold the same state
// bit for bit (within one build). Practice matches run unquantized.
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "engine/world.h"
#include "game/hit_tracker.h"
#include "game/match_rules.h"
#include "net/messages.h"

namespace sparring {

enum class Quantization { Off, On };

// A match's score as the wire and the replays carry it.
net::MatchStatus scoreOf(const Referee& match);

class MatchCore {
 public:
  // The tick rate is the rules' (tick_hz). Throws std::invalid_argument if the scene
  // is not two boxers with the same number of DOFs.
  MatchCore(const SceneDef& scene, const MatchRules& rules, Quantization quantization);

  static net::Shape shapeOf(const World& world);

  // One control tick. Each side's targets are clamped to its joint limits; an empty
  // span holds the targets that side had. Returns every punch that landed during it
  // (the rules score them while the match runs). A tick whose state is not finite (or,
  // quantized, does not encode) leaves the state at the last good one and fault() says
  // why; later ticks do nothing until a rematch, restart or restore.
  const std::vector<Hit>& tick(std::span<const double> red, std::span<const double> blue);
  // Empty while the match can go on.
  const std::string& fault() const { return fault_; }
  // Back to the opening state of a fresh match.
  void rematch();
  // A fresh match from this state, which becomes the opening state of later rematches.
  void restart(const WorldState& opening);
  // Continue from a state of this scene at the given tick (a client's resync, a replay
  // keyframe): punches in flight are forgotten, the match score stays.
  void restore(const WorldState& state, uint32_t tick);
  void restore(const WorldState& state, uint32_t tick, const net::MatchStatus& score);  // and the score and clock

  uint32_t tickCount() const { return ticks_; }
  bool quantized() const { return quantization_ == Quantization::On; }
  int tickHz() const { return rules_.tickHz; }
  double tickSeconds() const { return 1.0 / rules_.tickHz; }
  int stepsPerTick() const { return stepsPerTick_; }
  World& world() { return *world_; }
  const World& world() const { return *world_; }
  const MatchRules& rules() const { return rules_; }
  const Referee& referee() const { return referee_; }
  const HitTracker& hits() const { return hits_; }
  const WorldState& state() const { return state_; }  // after the last tick (quantized: as sent)
  uint64_t checksum() const { return checksum_; }
  const net::Shape& shape() const { return shape_; }
  net::MatchStatus status() const;

 private:
  // Takes the world's state as the match's (quantized if on); false, with fault_ set and
  // the world back at the last good state, if it cannot be.
  bool settle();

  MatchRules rules_;
  std::unique_ptr<World> world_;
  WorldState opening_;
  HitTracker hits_;
  Referee referee_;
  Quantization quantization_;
  int stepsPerTick_;
  net::Shape shape_;
  uint32_t ticks_ = 0;
  WorldState state_;
  uint64_t checksum_ = 0;
  std::vector<Hit> landed_;
  std::string fault_;
};

}  // namespace sparring
