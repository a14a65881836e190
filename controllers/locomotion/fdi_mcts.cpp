#include "controllers/locomotion/fdi_mcts.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <numeric>

namespace sparring {

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
}  // namespace

FdiMcts::FdiMcts(const World& world, GaitTask task, FdiMctsOptions settings, int threads)
    : task_(std::move(task)),
      settings_(settings),
      pool_(std::max(1, threads)),
      dofs_(world.dofCount(task_.character())),
      rng_(settings.seed),
      actor_(task_.stateSize(), world.dofCount(task_.character()), settings.actor, settings.seed ^ 0xac7u) {
  if (settings_.trajectories < 2 || settings_.horizon < 1)
    throw std::invalid_argument("FDI-MCTS needs at least 2 trajectories and a horizon of at least 1 step");
  for (int w = 0; w < pool_.threads(); ++w) {
    workers_.push_back(world.clone());
    if (settings_.quickPlanning) workers_.back()->setSolverMethod(SolverOptions::Method::Quick);
    if (settings_.planningIterations > 0) workers_.back()->setSolverIterations(settings_.planningIterations);
  }
  const CharacterDef& def = world.character(task_.character());
  for (const JointDef& j : def.joints)
    for (const DofDef& d : j.dofs) lo_.push_back(d.lo), hi_.push_back(d.hi);
  rest_ = def.readyPose;
  control_ = rest_;
  trajectories_.resize(settings_.trajectories);
}

FdiMcts::Role FdiMcts::roleOf(int slot) const {
  const FdiMctsOptions& s = settings_;
  int edge = s.oldBest;
  if (slot < edge) return bestControls_.empty() ? Role::Previous : Role::OldBest;
  const bool actor = actor_.ready();
  if (slot < (edge += s.actorExact)) return actor ? Role::ActorExact : Role::Previous;
  if (slot < (edge += s.actorInformed)) return actor ? Role::ActorInformed : Role::Previous;
  if (slot < (edge += s.free)) return Role::Free;
  if (slot < (edge += s.neighbour))
    return static_cast<int>(memoryStates_.size()) >= s.neighbours ? Role::Neighbour : Role::Previous;
  return Role::Previous;
}

void FdiMcts::mixture(const std::vector<Component>& parts, double* out) {
  bool informed = false;
  double weights = 0;
  for (const Component& c : parts) informed = informed || c.informed, weights += c.weight;
  std::normal_distribution<double> normal;
  for (int d = 0; d < dofs_; ++d) {
    double mean = 0;
    for (const Component& c : parts) mean += c.weight * c.mean[d];
    mean /= weights;
    double var = 0;
    for (const Component& c : parts) {
      const double spread = informed ? 0 : c.sigma;
      var += c.weight * ((mean - c.mean[d]) * (mean - c.mean[d]) + spread * spread);
    }
    var /= weights;
    out[d] = std::clamp(mean + std::sqrt(var) * normal(rng_), lo_[d], hi_[d]);
  }
}

void FdiMcts::sample(Trajectory& t, int slot, int depth, double* out) {
  const bool haveBest = !bestControls_.empty();
  // The difference prior: around the trajectory's own last control (around the rest
  // pose, wider, before there is any best trajectory to continue).
  const Component prior{haveBest ? t.lastControl.data() : rest_.data(), settings_.priorWeight,
                        (haveBest ? settings_.sigmaDeg : settings_.initialSigmaDeg) * kDeg, false};
  switch (roleOf(slot)) {
    case Role::OldBest: {
      const int d = std::min(depth + 1, settings_.horizon - 1);
      std::copy_n(bestControls_.data() + static_cast<size_t>(d) * dofs_, dofs_, out);
      return;
    }
    case Role::ActorExact: {
      actor_.predict(t.stateVector.data(), out);
      for (int d = 0; d < dofs_; ++d) out[d] = std::clamp(out[d], lo_[d], hi_[d]);
      return;
    }
    case Role::ActorInformed: {
      std::vector<double> a(dofs_);
      actor_.predict(t.stateVector.data(), a.data());
      mixture({prior, Component{a.data(), settings_.actorWeight, 0, true}}, out);
      return;
    }
    case Role::Free: mixture({prior}, out); return;
    case Role::Neighbour: {
      std::vector<int> near;
      nearestNeighbours(t.stateVector, near);
      std::vector<Component> parts{prior};
      for (int i : near) parts.push_back(Component{memoryControls_[i].data(), settings_.neighbourWeight, 0, true});
      mixture(parts, out);
      return;
    }
    case Role::Previous: {
      std::vector<Component> parts{prior};
      if (const double* previous = nearestPrevious(t.stateVector, depth))
        parts.push_back(Component{previous, settings_.previousWeight, 0, false});
      mixture(parts, out);
      return;
    }
  }
}

void FdiMcts::nearestNeighbours(const std::vector<double>& state, std::vector<int>& out) const {
  std::vector<std::pair<double, int>> dist(memoryStates_.size());
  for (size_t i = 0; i < memoryStates_.size(); ++i) {
    double d = 0;
    for (size_t k = 0; k < state.size(); ++k) d += std::abs(state[k] - memoryStates_[i][k]);
    dist[i] = {d, static_cast<int>(i)};
  }
  const int k = std::min<int>(settings_.neighbours, static_cast<int>(dist.size()));
  std::partial_sort(dist.begin(), dist.begin() + k, dist.end());
  out.clear();
  for (int i = 0; i < k; ++i) out.push_back(dist[i].second);
}

const double* FdiMcts::nearestPrevious(const std::vector<double>& state, int depth) const {
  if (previousStates_.empty()) return nullptr;
  // The previous step's depth d + 1 is this step's depth d (the world moved one step on).
  const int d = std::min(depth + 1, settings_.horizon - 1);
  const size_t n = state.size();
  double best = 1e300;
  const double* control = nullptr;
  for (size_t t = 0; t < previousStates_.size(); ++t) {
    const double* s = previousStates_[t].data() + d * n;
    double dist = 0;
    for (size_t k = 0; k < n; ++k) dist += std::abs(state[k] - s[k]);
    if (dist < best) best = dist, control = previousControls_[t].data() + static_cast<size_t>(d) * dofs_;
  }
  return control;
}

const std::vector<double>& FdiMcts::plan(const World& world) {
  const int c = task_.character();
  const int n = settings_.trajectories, horizon = settings_.horizon, stateSize = task_.stateSize();
  const WorldState root = world.capture();
  executedState_.assign(stateSize, 0);
  task_.state(world, executedState_);
  for (int i = 0; i < n; ++i) {
    Trajectory& t = trajectories_[i];
    t.state = root;
    t.stateVector = executedState_;
    t.lastControl = control_;
    t.controls.assign(static_cast<size_t>(horizon) * dofs_, 0);
    t.cost = t.lastStepCost = 0;
  }
  // Per trajectory, its state vector before each depth's control (for the next step's prior).
  std::vector<std::vector<double>> history(n, std::vector<double>(static_cast<size_t>(horizon) * stateSize));
  std::vector<char> brokenFlag(n);
  for (int depth = 0; depth < horizon; ++depth) {
    auto t0 = Clock::now();
    for (int i = 0; i < n; ++i) {
      Trajectory& t = trajectories_[i];
      std::copy(t.stateVector.begin(), t.stateVector.end(), history[i].begin() + static_cast<long>(depth) * stateSize);
      sample(t, i, depth, t.controls.data() + static_cast<size_t>(depth) * dofs_);
    }
    timing_.sampling += since(t0);  // includes the actor's and the neighbour search's share
    t0 = Clock::now();
    pool_.run(n, [&](int i, int worker) {
      Trajectory& t = trajectories_[i];
      World& w = *workers_[worker];
      w.restore(t.state);
      const double* u = t.controls.data() + static_cast<size_t>(depth) * dofs_;
      w.setTargets(c, std::span<const double>(u, dofs_));
      const Eigen::Vector3d com = w.centerOfMass(c);
      w.step();
      brokenFlag[i] = task_.broken(com, w);
      if (brokenFlag[i]) {
        // The released code's "broken" step: undo it and charge for it.
        w.restore(t.state);
        t.lastStepCost = settings_.brokenCost;
      } else {
        t.lastStepCost = task_.stepCost(w).total();
      }
      t.cost += t.lastStepCost;
      w.capture(t.state);
      task_.state(w, t.stateVector);
      t.lastControl.assign(u, u + dofs_);
    });
    for (char b : brokenFlag) broken_ += b;
    timing_.physics += since(t0);
    t0 = Clock::now();
    // Forks copy a survivor's history with it.
    if (!bestControls_.empty()) {
      double best = 1e300;
      for (const Trajectory& t : trajectories_) best = std::min(best, t.cost);
      const double limit = best + settings_.pruneMultiplier * prevEndStateCost_ + settings_.pruneMargin;
      std::vector<int> survivors;
      for (int i = 0; i < n; ++i)
        if (trajectories_[i].cost <= limit) survivors.push_back(i);
      if (survivors.empty()) continue;  // only if every cost were NaN; broken steps are charged, not NaN
      std::uniform_int_distribution<size_t> pick(0, survivors.size() - 1);
      for (int i = settings_.oldBest; i < n; ++i)
        if (trajectories_[i].cost > limit) {
          const int from = survivors[pick(rng_)];
          trajectories_[i] = trajectories_[from];
          history[i] = history[from];
        }
    }
    timing_.pruning += since(t0);
  }
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return trajectories_[a].cost < trajectories_[b].cost; });
  const Trajectory& best = trajectories_[order[0]];
  bestCost_ = best.cost;
  prevEndStateCost_ = best.lastStepCost;
  bestControls_ = best.controls;
  control_.assign(best.controls.begin(), best.controls.begin() + dofs_);
  const int top = std::max(1, static_cast<int>(n * settings_.topShare));
  previousStates_.resize(top);
  previousControls_.resize(top);
  for (int k = 0; k < top; ++k) {
    previousStates_[k] = history[order[k]];
    previousControls_[k] = trajectories_[order[k]].controls;
  }
  return control_;
}

const std::vector<double>& FdiMcts::step(World& world) {
  plan(world);
  world.setTargets(task_.character(), control_);
  world.step();
  const auto t0 = Clock::now();
  actor_.record(executedState_, control_);
  actor_.tick();
  timing_.actor += since(t0);
  if (static_cast<int>(memoryStates_.size()) < settings_.neighbourMemory) {
    memoryStates_.push_back(executedState_);
    memoryControls_.push_back(control_);
  } else {
    memoryStates_[memoryNext_] = executedState_;
    memoryControls_[memoryNext_] = control_;
    memoryNext_ = (memoryNext_ + 1) % memoryStates_.size();
  }
  ++steps_;
  return control_;
}

void FdiMcts::forgetPlans() {
  bestControls_.clear();
  previousStates_.clear();
  previousControls_.clear();
  prevEndStateCost_ = 0;
  control_ = rest_;
}

}  // namespace sparring
