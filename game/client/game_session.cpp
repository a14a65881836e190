#include "game/client/game_session.h"

#include <algorithm>

namespace sparring::client {

GameSession::GameSession(const SceneDef& scene, const ControllerSettings& settings, const MatchRules& rules,
                         double difficulty, int threads)
    : local_(scene, settings, settings, threads), match_(rules), ai_(kAi, settings.seed + 17, difficulty),
      settings_(settings) {
  // Open with both guards up: half a second in the ready stance.
  local_.setPassive(0, true);
  local_.setPassive(1, true);
  for (int i = 0; i < 15; ++i) local_.tick();
  local_.setPassive(0, false);
  local_.setPassive(1, false);
  opening_ = local_.world().capture();
  restart();
}

void GameSession::restart() {
  local_.restore(opening_);
  match_.rematch();
  previous_ = current_ = opening_;
  accumulator_ = 0;
  alpha_ = 1;
  path_.clear();
  history_.clear();
}

void GameSession::setHumanCommand(const BoxerCommand& c) {
  const BoxerCommand& now = local_.controller(kHuman).command();
  const bool changed = c.type != now.type || c.hand != now.hand || c.targetBone != now.targetBone ||
                       (c.point - now.point).norm() > 1e-9;
  local_.setCommand(kHuman, c);
  if (changed) received_.push_back(c);
}

void GameSession::tick() {
  // The wall time one tick gets at this speed, shared by the two controllers.
  const double tickWall = local_.tickSeconds() / speed_;
  for (int c = 0; c < 2; ++c) local_.controller(c).setBudget(0, std::clamp(0.4 * tickWall, 0.002, 0.25));
  local_.setCommand(kAi, match_.over() ? BoxerCommand::ready() : ai_.decide(local_.world(), local_.tickSeconds()));
  previous_ = current_;
  for (const Hit& h : local_.tick()) match_.onHit(h);
  match_.advance(local_.tickSeconds());
  current_ = local_.world().capture();
  ++ticks_;

  BoxerController& human = local_.controller(kHuman);
  const TickStats& st = human.stats();
  history_.push_back({st.evaluations, st.bestCost, st.wallSeconds * 1e3, st.bestTerms,
                      st.deadlineReached && st.generations <= 1});
  if (history_.size() > 300) history_.pop_front();
  // The commanded hand's predicted path (one more rollout of the chosen plan).
  human.evaluate(current_, {}, shiftPlan(human.plan()), 0, &path_);
}

int GameSession::update(double wallSeconds) {
  if (paused_) return 0;
  const double dt = local_.tickSeconds();
  accumulator_ += wallSeconds * speed_;
  int ran = 0;
  while (accumulator_ >= dt && ran < 2) {
    tick();
    accumulator_ -= dt;
    ++ran;
  }
  if (accumulator_ >= dt) accumulator_ = 0;  // behind: slow down rather than spiral
  alpha_ = std::clamp(accumulator_ / dt, 0.0, 1.0);
  return ran;
}

}  // namespace sparring::client
