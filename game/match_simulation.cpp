#include "game/match_simulation.h"

#include <cmath>
#include <stdexcept>

#include "net/state_codec.h"

namespace sparring {

net::Shape MatchSimulation::shapeOf(const World& world) {
  if (world.characterCount() != 2)
    throw std::invalid_argument("a network match needs a scene with exactly two boxers, '" + world.def().sourceFile +
                                "' has " + std::to_string(world.characterCount()));
  if (world.dofCount(0) != world.dofCount(1))
    throw std::invalid_argument("a network match needs two boxers with the same number of DOFs ('" +
                                world.def().sourceFile + "')");
  net::Shape s;
  s.bodies = world.bodyCount();
  s.dofs[0] = world.dofCount(0);
  s.dofs[1] = world.dofCount(1);
  return s;
}

MatchSimulation::MatchSimulation(const SceneDef& scene, const MatchRules& rules, double tickHz)
    : world_(std::make_unique<World>(scene)),
      initial_(world_->capture()),
      hits_(*world_, rules.damage),
      match_(rules),
      tickHz_(tickHz),
      stepsPerTick_(std::max(1, static_cast<int>(std::lround(1.0 / (tickHz * scene.timestep))))),
      shape_(shapeOf(*world_)) {
  settle();
}

void MatchSimulation::settle() {
  state_ = net::quantizeState(world_->capture(), shape_);
  world_->restore(state_);
  checksum_ = hashState(state_);
}

const std::vector<Hit>& MatchSimulation::tick(std::span<const double> red, std::span<const double> blue) {
  world_->setTargets(0, red);
  world_->setTargets(1, blue);
  landed_.clear();
  for (int s = 0; s < stepsPerTick_; ++s) {
    world_->step();
    for (const Hit& h : hits_.update(*world_)) {
      if (match_.onHit(h) > 0) landed_.push_back(h);
    }
  }
  match_.advance(tickSeconds());
  ++ticks_;
  settle();
  return landed_;
}

void MatchSimulation::rematch() {
  world_->restore(initial_);
  hits_.reset();
  match_.rematch();
  ticks_ = 0;
  settle();
}

net::MatchStatus MatchSimulation::status() const {
  net::MatchStatus s;
  for (int i = 0; i < 2; ++i) {
    s.health[i] = match_.health(i);
    s.landed[i] = static_cast<uint16_t>(std::min(match_.punchesLanded(i), 65535));
  }
  s.round = static_cast<uint8_t>(match_.round());
  s.roundTimeLeft = match_.roundTimeLeft();
  s.outcome = static_cast<uint8_t>(match_.outcome());
  s.winner = match_.winner();
  return s;
}

}  // namespace sparring
