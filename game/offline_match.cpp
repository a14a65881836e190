#include "game/offline_match.h"

namespace sparring {

ControllerOptions underRules(ControllerOptions settings, const MatchRules& rules) {
  settings.tickHz = rules.tickHz;
  settings.damage = rules.damage;
  return settings;
}

OfflineMatch::OfflineMatch(const SceneDef& scene, const MatchRules& rules, const ControllerOptions& red,
                       const ControllerOptions& blue, int threads, Quantization quantization)
    : core_(scene, rules, quantization) {
  controllers_[0] = std::make_unique<BoxerController>(scene, 0, underRules(red, rules), threads);
  controllers_[1] = std::make_unique<BoxerController>(scene, 1, underRules(blue, rules), threads);
}

void OfflineMatch::restore(const WorldState& state) {
  core_.restore(state, core_.tickCount());
  for (auto& c : controllers_) c->forgetPlan();
}

void OfflineMatch::restart(const WorldState& opening) {
  core_.restart(opening);
  for (auto& c : controllers_) c->forgetPlan();
}

const std::vector<Hit>& OfflineMatch::tick() {
  const WorldState now = core_.world().capture();
  std::vector<double>* actions = actions_;
  actions[0].clear(), actions[1].clear();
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
  return core_.tick(actions[0], actions[1]);  // a passive boxer's empty action holds its targets
}

}  // namespace sparring
