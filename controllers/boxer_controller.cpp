#include "controllers/boxer_controller.h"
#include "controllers/tick_clock.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <stdexcept>

namespace sparring {

namespace {
using Clock = std::chrono::steady_clock;
constexpr double kWarmSigmaFloor = 0.6;  // see tick()
}  // namespace

BoxerController::BoxerController(const SceneDef& scene, int self, ControllerOptions settings, int threads)
    : planningScene_(scene), self_(self), settings_(std::move(settings)), rng_(settings_.seed) {
  if (scene.characters.size() != 2) throw std::invalid_argument("the boxer controller needs a two-character scene");
  if (self < 0 || self > 1) throw std::invalid_argument("self must be 0 or 1");
  opponent_ = 1 - self;
  // A cheaper physics model may be used for planning than for the match.
  planningScene_.timestep = 1.0 / settings_.planning.rateHz;
  planningScene_.solver.iterations = settings_.planning.solverIterations;
  for (int t = 0; t < std::max(1, threads); ++t) workers_.push_back(std::make_unique<World>(planningScene_));
  pool_ = std::make_unique<RolloutPool>(std::max(1, threads));

  const CharacterDef& me = scene.characters[self].def;
  dofs_ = me.dofCount();
  for (const auto& j : me.joints)
    for (const auto& d : j.dofs) lo_.push_back(d.lo), hi_.push_back(d.hi);
  ready_ = me.readyPose;
  for (const auto& j : scene.characters[opponent_].def.joints)
    for (const auto& d : j.dofs) oppLo_.push_back(d.lo), oppHi_.push_back(d.hi);
  for (int h = 0; h < 2; ++h) {
    hand_[h] = me.effectorIndex(settings_.hands[h]);
    if (hand_[h] < 0) throw std::invalid_argument("character has no effector '" + settings_.hands[h] + "'");
  }
  head_ = me.boneIndex("head");
  if (static_cast<int>(settings_.costs.poseDof.size()) != dofs_) settings_.costs.poseDof.assign(dofs_, 1.0);
  hits_ = std::make_unique<HitClassifier>(*workers_[0], settings_.damage);
  action_.assign(ready_.begin(), ready_.end());
  buildOptimizer();
}

void BoxerController::setSettings(const ControllerOptions& s) {
  const bool modelChanged = s.planning.rateHz != settings_.planning.rateHz ||
                            s.planning.solverIterations != settings_.planning.solverIterations;
  settings_ = s;
  if (static_cast<int>(settings_.costs.poseDof.size()) != dofs_) settings_.costs.poseDof.assign(dofs_, 1.0);
  if (modelChanged) {
    planningScene_.timestep = 1.0 / settings_.planning.rateHz;
    planningScene_.solver.iterations = settings_.planning.solverIterations;
    for (auto& w : workers_) w = std::make_unique<World>(planningScene_);
  }
  buildOptimizer();
}

void BoxerController::buildOptimizer() {
  knotTicks_ = std::max(1, static_cast<int>(std::lround(settings_.horizon * settings_.tickHz / kSplineKnots)));
  ticks_ = kSplineKnots * knotTicks_;
  opponentPlanTicks_ = static_cast<int>(std::lround(settings_.opponentPlanSeconds * settings_.tickHz));
  stepsPerTick_ = physicsStepsPerTick(settings_.tickHz, 1.0 / settings_.planning.rateHz);
  OptimizerOptions o;
  o.populationSize = settings_.population;
  o.seed = settings_.seed;
  o.eigenGapMultiplier = settings_.eigenGapMultiplier;
  o.tolFun = o.tolX = 0;  // the budget decides
  o.lower.resize(kSplineKnots * dofs_);
  o.upper.resize(kSplineKnots * dofs_);
  for (int k = 0; k < kSplineKnots; ++k)
    for (int d = 0; d < dofs_; ++d) o.lower[k * dofs_ + d] = lo_[d], o.upper[k * dofs_ + d] = hi_[d];
  optimizer_ = makeOptimizer(settings_.optimizer, kSplineKnots * dofs_, o);
  fitness_.resize(optimizer_->populationSize());
  results_.resize(optimizer_->populationSize());
}

Eigen::Vector3d BoxerController::commandTarget(const World& w, int hand) const {
  switch (command_.type) {
    case CommandType::MoveHand: return command_.point;
    case CommandType::Punch: {
      const int bone = std::clamp(command_.targetBone, 0, static_cast<int>(w.character(opponent_).bones.size()) - 1);
      return w.bonePosition(opponent_, bone) + w.boneRotation(opponent_, bone) * command_.point;
    }
    case CommandType::Guard: {
      const double yaw = w.def().characters[self_].yaw;
      Eigen::Vector3d offset = settings_.guardOffset;
      if (hand == 1) offset.y() = -offset.y();
      return w.bonePosition(self_, head_) + Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * offset;
    }
    case CommandType::Ready: break;
  }
  return w.effectorPosition(self_, hand_[hand]);
}

RolloutResult BoxerController::rollout(World& w, const WorldState& now, const OpponentModel& opponent,
                                       const TargetPlan& plan, const Eigen::Ref<const Eigen::VectorXd>& knots,
                                       std::vector<Eigen::Vector3d>* handPath) {
  thread_local std::vector<double> own, previous, opp, angles;
  own.resize(dofs_);
  angles.resize(dofs_);
  w.restore(now);
  {
    auto executing = w.targets(self_);
    previous.assign(executing.begin(), executing.end());
  }
  opp.resize(oppLo_.size());
  const CostWeights& c = settings_.costs;
  const int hand = command_.hand == 1 ? 1 : 0;
  const int handBone = w.character(self_).effectors[hand_[hand]].bone;
  RolloutResult r;
  if (handPath) handPath->clear();
  for (int k = 1; k <= ticks_; ++k) {
    evaluatePlan(plan, knots, k, lo_, hi_, own);
    w.setTargets(self_, own);
    if (!opponent.plan.empty()) {
      evaluatePlan(opponent.plan, opponent.ageTicks + std::min(k, opponentPlanTicks_), oppLo_, oppHi_, opp);
      w.setTargets(opponent_, opp);
    }
    for (int s = 0; s < stepsPerTick_; ++s) {
      w.step();
      if (command_.type != CommandType::Punch || r.hit) continue;
      for (const Contact& contact : w.contacts()) {
        auto h = hits_->classify(w, contact);
        if (!h || h->attacker != self_ || h->handBone != handBone || h->defenderBone != command_.targetBone) continue;
        if ((h->position - commandTarget(w, hand)).norm() > settings_.punchRadius) continue;
        r.bestMomentum = std::max(r.bestMomentum, h->momentum);
        if (h->momentum >= settings_.punchMargin * settings_.damage.minMomentum) r.hit = true;
      }
    }
    // Costs of the visited state.
    w.jointAngles(self_, angles, {});
    double pose = 0, effort = 0;
    for (int d = 0; d < dofs_; ++d) {
      const double e = angles[d] - ready_[d];
      pose += c.poseDof[d] * e * e;
      const double change = own[d] - previous[d];
      effort += change * change;
      previous[d] = own[d];
    }
    r.terms.pose += c.pose * pose / dofs_;
    r.terms.effort += c.effort * effort;
    const Eigen::Vector3d handPos = w.effectorPosition(self_, hand_[hand]);
    if (handPath) handPath->push_back(handPos);
    switch (command_.type) {
      case CommandType::MoveHand: r.terms.move += c.move * (handPos - commandTarget(w, hand)).squaredNorm(); break;
      case CommandType::Guard:
        for (int h = 0; h < 2; ++h)
          r.terms.guard += c.guard * (w.effectorPosition(self_, hand_[h]) - commandTarget(w, h)).squaredNorm();
        break;
      case CommandType::Punch:
        if (!r.hit) r.terms.punch += c.punchDistance * (handPos - commandTarget(w, hand)).squaredNorm();
        break;
      case CommandType::Ready: break;
    }
  }
  if (command_.type == CommandType::Punch && !r.hit)
    r.terms.punch += c.punchMiss * (1 - 0.5 * std::min(1.0, r.bestMomentum / (settings_.punchMargin * settings_.damage.minMomentum)));
  return r;
}

RolloutResult BoxerController::evaluate(const WorldState& now, const OpponentModel& opponent,
                                        const TargetPlan& candidate, int worker,
                                        std::vector<Eigen::Vector3d>* handPath) {
  return rollout(*workers_.at(worker), now, opponent, candidate, candidate.knots, handPath);
}

void BoxerController::seedFirstGeneration(const TargetPlan& shifted) {
  const int lambda = optimizer_->populationSize();
  const int previous = std::max(1, static_cast<int>(std::lround(settings_.seedPreviousFraction * lambda)));
  const int ready = std::min(lambda - previous, static_cast<int>(std::lround(settings_.seedReadyFraction * lambda)));
  Eigen::VectorXd x(kSplineKnots * dofs_), readyKnots(kSplineKnots * dofs_);
  for (int k = 0; k < kSplineKnots; ++k)
    for (int d = 0; d < dofs_; ++d) readyKnots[k * dofs_ + d] = ready_[d];
  // Column 0 continues the previous plan exactly, so a tick never does worse than it.
  for (int i = 0; i < previous; ++i) {
    x = shifted.knots;
    if (i > 0)
      for (int j = 0; j < x.size(); ++j) x[j] += settings_.seedNoise * normal_(rng_);
    optimizer_->inject(i, x);
  }
  for (int i = 0; i < ready; ++i) {
    x = readyKnots;
    if (i > 0)
      for (int j = 0; j < x.size(); ++j) x[j] += settings_.seedNoise * normal_(rng_);
    optimizer_->inject(previous + i, x);
  }
}

std::span<const double> BoxerController::tick(const WorldState& now, const OpponentModel& opponent) {
  const auto t0 = Clock::now();
  if (settings_.seedPerTick) {
    // SplitMix64 of (steps, boxer): a stream per tick and boxer that anyone can recompute.
    uint64_t z = static_cast<uint64_t>(now.stepCount) * 2 + static_cast<uint64_t>(self_) + 0x9e3779b97f4a7c15ull;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    z ^= z >> 31;
    rng_.seed(z);
    normal_.reset();
    optimizer_->reseed(z ^ 0x5851f42d4c957f2dull);
  }
  // The plan executing now, seen from this tick (exactly the same curve).
  TargetPlan shifted;
  if (plan_.empty() || plan_.knotTicks != knotTicks_) {
    World& w = *workers_[0];
    w.restore(now);
    shifted = holdPlan(w.targets(self_), knotTicks_);
  } else {
    shifted = shiftPlan(plan_);
  }

  // Costs of other ticks do not compare: the best-so-far is always cleared. The learned
  // distribution carries over while its step size stays within [0.6, 1] of the
  // command's sigma; below that a punch explores too little (punch at 15 evaluations a
  // tick: 92 % with a floor of 0.25, 97 % with 0.6).
  const double sigma = command_.type == CommandType::Punch ? settings_.punchSigma : settings_.sigma;
  const bool warm = settings_.keepDistribution && !plan_.empty() && optimizer_->sigma() > kWarmSigmaFloor * sigma &&
                    optimizer_->sigma() < sigma;
  if (warm) optimizer_->recenter(shifted.knots);
  else optimizer_->reset(shifted.knots, sigma, /*clearBest=*/true);
  stats_ = TickStats{};
  const int lambda = optimizer_->populationSize();
  const auto deadline = t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(settings_.deadlineSeconds));
  const bool useDeadline = settings_.deadlineSeconds > 0;
  RolloutResult best;
  double bestCost = std::numeric_limits<double>::infinity();
  bestKnots_ = shifted.knots;
  for (;;) {
    const Eigen::MatrixXd& pop = optimizer_->ask();
    // From the second generation on, column 0 is the tick's best so far with its known
    // cost: rollouts are deterministic, so simulating it again would waste one, and CMA-ES
    // then pulls its mean toward a lucky early find instead of averaging it away
    // (Hansen 2011, injecting solutions into CMA-ES).
    const bool carryBest = stats_.generations > 0 && std::isfinite(bestCost);
    if (stats_.generations == 0) seedFirstGeneration(shifted);
    else if (carryBest) optimizer_->inject(0, bestKnots_);
    std::atomic<bool> late{false};
    pool_->run(lambda, [&](int k, int worker) {
      if (carryBest && k == 0) {
        results_[0] = best;
        fitness_[0] = bestCost;
        return;
      }
      // Anytime: past the deadline the rest of the generation is skipped (column 0,
      // the continued plan, is always evaluated first by worker 0).
      if (useDeadline && k > 0 && Clock::now() > deadline) {
        late = true;
        fitness_[k] = std::numeric_limits<double>::infinity();
        return;
      }
      results_[k] = rollout(*workers_[worker], now, opponent, shifted, pop.col(k), nullptr);
      fitness_[k] = results_[k].cost();
    });
    int evaluated = 0;
    for (int k = carryBest ? 1 : 0; k < lambda; ++k) {
      if (!std::isfinite(fitness_[k])) continue;
      ++evaluated;
      if (fitness_[k] < bestCost) bestCost = fitness_[k], best = results_[k], bestKnots_ = pop.col(k);
    }
    stats_.evaluations += evaluated;
    ++stats_.generations;
    // A generation cut short by the deadline is not told: unevaluated candidates
    // would enter the update as if ranked.
    if (late) {
      stats_.deadlineReached = true;
      break;
    }
    optimizer_->tell(fitness_);
    if (useDeadline && Clock::now() > deadline) {
      stats_.deadlineReached = true;
      break;
    }
    // The next generation re-uses the best so far, so it costs lambda - 1 rollouts.
    const int nextCost = std::isfinite(bestCost) ? lambda - 1 : lambda;
    if (settings_.evaluationsPerTick > 0 && stats_.evaluations + nextCost > settings_.evaluationsPerTick) break;
  }
  plan_ = shifted;
  plan_.knots = bestKnots_;
  action_.resize(dofs_);
  evaluatePlan(plan_, 1, lo_, hi_, action_);
  stats_.bestCost = bestCost;
  stats_.bestTerms = best.terms;
  stats_.predictsHit = best.hit;
  stats_.wallSeconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return action_;
}

TargetPlan BoxerController::meanPlan() const {
  TargetPlan p = plan_;
  if (!p.empty() && optimizer_->mean().size() == p.knots.size()) p.knots = optimizer_->mean();
  return p;
}

}  // namespace sparring
