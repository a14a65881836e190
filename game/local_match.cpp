#include "game/local_match.h"

#include <cmath>

namespace sparring {

LocalMatch::LocalMatch(const SceneDef& scene, const ControllerSettings& red, const ControllerSettings& blue,
                       int threads)
    : world_(std::make_unique<World>(scene)) {
  controllers_[0] = std::make_unique<BoxerController>(scene, 0, red, threads);
  controllers_[1] = std::make_unique<BoxerController>(scene, 1, blue, threads);
  hits_ = std::make_unique<HitTracker>(*world_, red.damage);
  stepsPerTick_ = std::max(1, static_cast<int>(std::lround(1.0 / (red.tickHz * scene.timestep))));
}

void LocalMatch::restore(const WorldState& state) {
  world_->restore(state);
  for (auto& c : controllers_) c->forgetPlan();
  hits_->reset();
}

const std::vector<Hit>& LocalMatch::tick() {
  const WorldState now = world_->capture();
  std::vector<double> actions[2];
  // Both plans of the previous tick, one tick old by now, taken before either boxer
  // plans: otherwise blue saw the plan red had just made and won 9 of 10 AI matches.
  const TargetPlan previous[2] = {controllers_[0]->plan(), controllers_[1]->plan()};
  for (int c = 0; c < 2; ++c) {
    if (passive_[c]) continue;
    OpponentModel opponent;
    opponent.plan = previous[1 - c];
    opponent.ageTicks = opponent.plan.empty() ? 0 : 1;
    auto a = controllers_[c]->tick(now, opponent);
    actions[c].assign(a.begin(), a.end());
  }
  for (int c = 0; c < 2; ++c)
    if (!passive_[c]) world_->setTargets(c, actions[c]);
  landed_.clear();
  for (int s = 0; s < stepsPerTick_; ++s) {
    world_->step();
    for (const Hit& h : hits_->update(*world_)) landed_.push_back(h);
  }
  ++ticks_;
  return landed_;
}

}  // namespace sparring
