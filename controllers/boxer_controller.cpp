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
// m past a punch's point the reach seeds aim (one seed each): the glove still moves when it gets there.
constexpr double kPunchThrough[] = {0.1, 0.3};
}  // namespace

bool commandReleasesCommitment(const BoxerCommand& before, const BoxerCommand& now, double releaseMeters) {
  if (before.type != now.type) return true;
  switch (now.type) {
    case CommandType::Ready:
    case CommandType::Guard: return false;
    case CommandType::MoveHand:
    case CommandType::Punch:
      return before.hand != now.hand || before.targetBone != now.targetBone || (now.point - before.point).norm() > releaseMeters;
  }
  return true;
}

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
  for (int h = 0; h < 2; ++h) reach_[h] = std::make_unique<ArmReach>(me, hand_[h]);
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
    if (static_cast<size_t>(k * dofs_) <= committedTargets_.size()) {
      const double* committed = committedTargets_.data() + (k - 1) * dofs_;
      double deviation = 0;
      for (int d = 0; d < dofs_; ++d) deviation += (own[d] - committed[d]) * (own[d] - committed[d]);
      r.terms.commit += settings_.commitment.weight * deviation;
    }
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
  // The plan executing now, seen from this tick (exactly the same curve).
  TargetPlan shifted;
  if (plan_.empty() || plan_.knotTicks != knotTicks_) {
    World& w = *workers_[0];
    w.restore(now);
    shifted = holdPlan(w.targets(self_), knotTicks_);
  } else {
    shifted = shiftPlan(plan_);
  }

  // A plan to continue, made for what is still asked: the commitment holds.
  const CommitmentOptions& commitment = settings_.commitment;
  const bool released = plan_.empty() || commandReleasesCommitment(lastCommand_, command_, commitment.releaseMeters);
  sinceRelease_ = released ? 0 : sinceRelease_ + 1;
  // A punch searches free for a landing plan for its first punchSearchTicks.
  const bool searching = command_.type == CommandType::Punch && sinceRelease_ < commitment.punchSearchTicks && !stats_.predictsHit;
  const bool committed = commitment.on() && !released && !searching;
  lastCommand_ = command_;
  commitTo(shifted, committed);

  // Costs of other ticks do not compare: the best-so-far is always cleared. The learned
  // distribution carries over while its step size stays within [0.6, 1] of the
  // command's sigma; below that a punch explores too little (punch at 15 evaluations a
  // tick: 92 % with a floor of 0.25, 97 % with 0.6). Frozen knots collapse it, so a
  // frozen plan's release starts afresh.
  const double sigma = command_.type == CommandType::Punch ? settings_.punchSigma : settings_.sigma;
  const bool warm = settings_.keepDistribution && !plan_.empty() && optimizer_->sigma() > kWarmSigmaFloor * sigma &&
                    optimizer_->sigma() < sigma && !(commitment.mode == CommitmentMode::Freeze && released);
  if (warm) optimizer_->recenter(shifted.knots);
  else optimizer_->reset(shifted.knots, sigma, /*clearBest=*/true);
  stats_ = TickStats{};
  stats_.committed = committed;
  Eigen::VectorXd reachKnots;
  RolloutResult continued;  // column 0 of the first generation: the shifted plan itself
  double continuedCost = std::numeric_limits<double>::infinity();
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
    // Column 0 is the continued plan (first generation) or the carried best: kept as it is.
    const int firstSampled = stats_.generations == 0 || carryBest ? 1 : 0;
    if (!knotScale_.empty()) shapeCandidates(pop, firstSampled);
    if (frozenKnots_ > 0) freezeCandidates(pop, shifted.knots, firstSampled);
    // A new command's search (and a punch's, while it is free) starts from reaching seeds
    // too, in the first columns after the continued plan: a deadline never skips them.
    if (stats_.generations == 0 && !committed && commitment.on() && commitment.reachSeed)
      for (int i = 0; i < 2 && i + 2 < lambda; ++i)
        if (reachSeedFor(now, shifted, kPunchThrough[i], reachKnots)) optimizer_->inject(1 + i, reachKnots);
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
    if (stats_.generations == 0) continued = results_[0], continuedCost = fitness_[0];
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
  // Margin: a switch must save a share of the continued plan's own cost, whatever the
  // command's scale.
  if (committed && commitment.mode == CommitmentMode::Margin && std::isfinite(continuedCost) &&
      !(bestCost < (1 - commitment.margin) * continuedCost)) {
    bestKnots_ = shifted.knots, best = continued, bestCost = continuedCost;
    stats_.keptPlan = true;
  }
  commitTo(shifted, false);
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

void BoxerController::commitTo(const TargetPlan& shifted, bool committed) {
  committedTargets_.clear();
  frozenKnots_ = 0;
  knotScale_.clear();
  if (!committed) return;
  const int ticks = std::min(settings_.commitment.ticks, ticks_);
  if (settings_.commitment.shapeSearch) {
    // A knot's influence on the targets of each tick of the horizon (the curve is linear
    // in the knots): the sum of squares within the committed ticks and past them.
    TargetPlan unit = holdPlan(std::vector<double>(1, 0.0), shifted.knotTicks);
    unit.phase = shifted.phase;
    const std::vector<double> lo(1, -1e9), hi(1, 1e9);
    double target = 0;
    for (int j = 0; j < kSplineKnots; ++j) {
      unit.knots.setZero();
      unit.knots[j] = 1;
      double inside = 0, outside = 0;
      for (int k = 1; k <= ticks_; ++k) {
        evaluatePlan(unit, k, lo, hi, std::span<double>(&target, 1));
        (k <= ticks ? inside : outside) += target * target;
      }
      knotScale_.push_back(inside + outside > 0 ? std::sqrt(outside / (inside + outside)) : 1.0);
    }
  }
  switch (settings_.commitment.mode) {
    case CommitmentMode::Deviation:
      committedTargets_.resize(static_cast<size_t>(ticks) * dofs_);
      for (int k = 1; k <= ticks; ++k)
        evaluatePlan(shifted, k, lo_, hi_, std::span<double>(committedTargets_.data() + (k - 1) * dofs_, dofs_));
      break;
    case CommitmentMode::Freeze: {
      // Tick k lies in the segment floor((phase + k) / knotTicks), which the knots up to
      // two past its start shape (Catmull-Rom tangents): see target_spline.h.
      const int lastSegment = (shifted.phase + ticks) / shifted.knotTicks;
      frozenKnots_ = std::min(kSplineKnots, lastSegment + 2);
      break;
    }
    case CommitmentMode::Off:
    case CommitmentMode::Margin: break;
  }
}

void BoxerController::freezeCandidates(const Eigen::MatrixXd& pop, const Eigen::VectorXd& shiftedKnots, int firstColumn) {
  const int held = frozenKnots_ * dofs_;
  Eigen::VectorXd x;
  for (int k = firstColumn; k < pop.cols(); ++k) {
    x = pop.col(k);
    x.head(held) = shiftedKnots.head(held);
    optimizer_->inject(k, x);
  }
}

bool BoxerController::reachSeedFor(const WorldState& now, const TargetPlan& shifted, double through, Eigen::VectorXd& knots) {
  if (command_.type == CommandType::Ready) return false;
  if (command_.type != CommandType::Punch && through != kPunchThrough[0]) return false;  // one seed is enough to reach a point
  World& w = *workers_[0];
  knots = shifted.knots;
  for (int h = 0; h < 2; ++h) {
    if (command_.type != CommandType::Guard && h != (command_.hand == 1 ? 1 : 0)) continue;
    w.restore(now);
    Eigen::Vector3d target = commandTarget(w, h);
    if (command_.type == CommandType::Punch) {
      // Aim through the point, so that the glove still moves when it gets there.
      const Eigen::Vector3d from = w.effectorPosition(self_, hand_[h]);
      if ((target - from).norm() > 1e-6) target += through * (target - from).normalized();
    }
    const std::vector<double> angles = reach_[h]->solve(w, now, self_, target);
    for (int k = 0; k < kSplineKnots; ++k)
      for (int d : reach_[h]->dofs()) knots[k * dofs_ + d] = std::clamp(angles[d], lo_[d], hi_[d]);
  }
  return true;
}

void BoxerController::shapeCandidates(const Eigen::MatrixXd& pop, int firstColumn) {
  const Eigen::VectorXd& mean = optimizer_->mean();
  Eigen::VectorXd x;
  for (int k = firstColumn; k < pop.cols(); ++k) {
    x = pop.col(k);
    for (int j = 0; j < kSplineKnots; ++j)
      x.segment(j * dofs_, dofs_) = mean.segment(j * dofs_, dofs_) + knotScale_[j] * (x.segment(j * dofs_, dofs_) - mean.segment(j * dofs_, dofs_));
    optimizer_->inject(k, x);
  }
}

}  // namespace sparring
