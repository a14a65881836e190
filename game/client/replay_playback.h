#pragma once
// Plays a replay back for the viewer, without GL: a MatchCore of the replay's content
// steps its recorded targets tick by tick at display time x speed (0.12x-2x); paused,
// time stands still. Seeking restores the nearest keyframe at or before the tick (its
// state and score) and simulates the rest, so any tick is a few keyframe intervals
// away at most. Re-entering hands the current state to a practice match.
#include <memory>
#include <string>

#include "game/content.h"
#include "game/match_core.h"
#include "game/replay.h"

namespace sparring::client {

// A replay's moment, to continue as a practice match from.
struct ReplayReentry {
  WorldState state;
  net::MatchStatus score;
};

class ReplayPlayback {
 public:
  // Throws ReplayError when the file cannot be read or was recorded with other content
  // or another build (the simulation would differ).
  ReplayPlayback(const std::string& path, const Content& content);

  void advance(double seconds);  // display time
  void seek(uint32_t tick);      // clamped to the replay's length
  void setPaused(bool p) { paused_ = p; }
  bool paused() const { return paused_; }
  void setSpeed(double s) { speed_ = s; }
  double speed() const { return speed_; }

  uint32_t tick() const { return core_->tickCount(); }
  uint32_t ticks() const { return static_cast<uint32_t>(replay_.ticks.size()); }
  bool atEnd() const { return tick() >= ticks(); }
  double seconds() const { return tick() * core_->tickSeconds(); }
  double tickSeconds() const { return core_->tickSeconds(); }
  // Whether every tick played so far reproduced its recorded checksum.
  bool faithful() const { return faithful_; }
  const Replay& replay() const { return replay_; }
  const Referee& referee() const { return core_->referee(); }
  const WorldState& previous() const { return previous_; }
  const WorldState& current() const { return core_->state(); }
  net::MatchStatus score() const { return core_->status(); }
  double alpha() const { return alpha_; }
  ReplayReentry reentry() const { return {current(), score()}; }

 private:
  void step();

  Replay replay_;
  std::unique_ptr<MatchCore> core_;
  WorldState previous_;
  double time_ = 0, speed_ = 1, alpha_ = 1;
  bool paused_ = false, faithful_ = true;
};

}  // namespace sparring::client
