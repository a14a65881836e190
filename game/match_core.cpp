#include "game/match_core.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "net/state_codec.h"
#include "controllers/tick_clock.h"

namespace sparring {

net::Shape MatchCore::shapeOf(const World& world) {
  if (world.characterCount() != 2)
    throw std::invalid_argument("a match needs a scene with exactly two boxers, '" + world.def().sourceFile +
                                "' has " + std::to_string(world.characterCount()));
  if (world.dofCount(0) != world.dofCount(1))
    throw std::invalid_argument("a match needs two boxers with the same number of DOFs ('" +
                                world.def().sourceFile + "')");
  net::Shape s;
  s.bodies = world.bodyCount();
  s.dofs[0] = world.dofCount(0);
  s.dofs[1] = world.dofCount(1);
  return s;
}

MatchCore::MatchCore(const SceneDef& scene, const MatchRules& rules, Quantization quantization)
    : rules_(rules),
      world_(std::make_unique<World>(scene)),
      opening_(world_->capture()),
      hits_(*world_, rules.damage),
      referee_(rules),
      quantization_(quantization),
      stepsPerTick_(physicsStepsPerTick(rules.tickHz, scene.timestep)),
      shape_(shapeOf(*world_)) {
  if (!settle())
    throw std::invalid_argument("the opening state of '" + scene.sourceFile + "' cannot be played: " + fault_);
}

namespace {
bool finiteState(const WorldState& s) {
  auto finite = [](const double* v, size_t n) { return std::all_of(v, v + n, [](double x) { return std::isfinite(x); }); };
  for (const BodyState& b : s.bodies)
    if (!finite(b.position, 3) || !finite(b.quaternion, 4) || !finite(b.linearVelocity, 3) || !finite(b.angularVelocity, 3))
      return false;
  return finite(s.targets.data(), s.targets.size());
}
}  // namespace

bool MatchCore::settle() {
  WorldState next = world_->capture();
  if (quantization_ == Quantization::On) {
    std::optional<WorldState> sent = net::quantizeState(next, shape_);
    if (!sent) fault_ = "the state after tick " + std::to_string(ticks_) + " does not encode (a value out of range)";
    else next = std::move(*sent);
  } else if (!finiteState(next)) {
    fault_ = "the state after tick " + std::to_string(ticks_) + " is not finite";
  }
  if (!fault_.empty()) {
    if (!state_.bodies.empty()) world_->restore(state_);
    return false;
  }
  if (quantization_ == Quantization::On) world_->restore(next);
  state_ = std::move(next);
  checksum_ = hashState(state_);
  return true;
}

const std::vector<Hit>& MatchCore::tick(std::span<const double> red, std::span<const double> blue) {
  landed_.clear();
  if (!fault_.empty()) return landed_;
  if (!red.empty()) world_->setTargets(0, red);
  if (!blue.empty()) world_->setTargets(1, blue);
  for (int s = 0; s < stepsPerTick_; ++s) {
    world_->step();
    for (const Hit& h : hits_.update(*world_)) {
      referee_.onHit(h);
      landed_.push_back(h);
    }
  }
  referee_.advance(tickSeconds());
  ++ticks_;
  settle();
  return landed_;
}

void MatchCore::rematch() { restart(opening_); }

void MatchCore::restart(const WorldState& opening) {
  opening_ = opening;
  world_->restore(opening_);
  hits_.reset();
  referee_.rematch();
  ticks_ = 0;
  fault_.clear();
  settle();
}

void MatchCore::restore(const WorldState& state, uint32_t tick) {
  world_->restore(state);
  hits_.reset();
  ticks_ = tick;
  fault_.clear();
  settle();
}

void MatchCore::restore(const WorldState& state, uint32_t tick, const net::MatchStatus& s) {
  restore(state, tick);
  const double health[2] = {s.health[0], s.health[1]};
  const int landed[2] = {s.landed[0], s.landed[1]};
  referee_.restore(health, landed, s.round, s.roundTimeLeft, static_cast<MatchOutcome>(s.outcome), s.winner);
}

net::MatchStatus scoreOf(const Referee& match) {
  net::MatchStatus s;
  for (int i = 0; i < 2; ++i) {
    s.health[i] = match.health(i);
    s.landed[i] = static_cast<uint16_t>(std::min(match.punchesLanded(i), 65535));
  }
  s.round = static_cast<uint8_t>(match.round());
  s.roundTimeLeft = match.roundTimeLeft();
  s.outcome = static_cast<uint8_t>(match.outcome());
  s.winner = match.winner();
  return s;
}

net::MatchStatus MatchCore::status() const { return scoreOf(referee_); }

}  // namespace sparring
