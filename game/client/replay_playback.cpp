#include "game/client/replay_playback.h"

#include <algorithm>

namespace sparring::client {

ReplayPlayback::ReplayPlayback(const std::string& path, const Content& content) : replay_(loadReplay(path)) {
  const std::string problem = replayIncompatibility(replay_, content);
  if (!problem.empty()) throw ReplayError(path + ": " + problem);
  core_ = std::make_unique<MatchCore>(content.scene, replayRules(replay_, content.rules), replay_.quantized ? Quantization::On : Quantization::Off);
  startReplay(*core_, replay_);
  previous_ = core_->state();
}

void ReplayPlayback::step() {
  if (atEnd()) return;
  previous_ = core_->state();
  const ReplayTick& t = replay_.ticks[tick()];
  core_->tick(t.targets[0], t.targets[1]);
  if (core_->checksum() != t.checksum) faithful_ = false;
}

void ReplayPlayback::advance(double seconds) {
  if (paused_ || atEnd()) {
    alpha_ = 1;
    return;
  }
  time_ += std::max(0.0, seconds) * speed_;
  const double dt = core_->tickSeconds();
  for (int n = 0; time_ >= dt && n < 8; ++n) {  // a slow display slows the replay instead of spiralling
    time_ -= dt;
    step();
  }
  time_ = std::min(time_, dt);
  alpha_ = std::clamp(time_ / dt, 0.0, 1.0);
}

void ReplayPlayback::seek(uint32_t target) {
  target = std::min(target, ticks());
  const ReplayKeyframe* from = nullptr;
  for (const ReplayKeyframe& k : replay_.keyframes)
    if (k.tick <= target && (!from || k.tick > from->tick)) from = &k;
  if (target < tick() || (from && from->tick > tick())) {  // jump: to the keyframe, or back to the opening
    if (from) core_->restore(from->state, from->tick, from->status);
    else startReplay(*core_, replay_);
  }
  while (tick() < target) step();
  previous_ = core_->state();
  time_ = 0, alpha_ = 1;
}

}  // namespace sparring::client
