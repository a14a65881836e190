#include "game/scenarios.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <memory>
#include <random>

#include "controllers/boxer_tasks.h"
#include "game/ai_commander.h"
#include "game/offline_match.h"
#include "game/stats.h"
#include "controllers/tick_clock.h"

namespace sparring {

namespace {

using Clock = std::chrono::steady_clock;

// Tick statistics of one controller across a scenario.
struct TickLog {
  std::vector<double> ms;
  long evaluations = 0, ticks = 0, committed = 0;
  void add(const TickStats& s) {
    ms.push_back(s.wallSeconds * 1e3);
    evaluations += s.evaluations;
    ++ticks;
    committed += s.committed;
  }
  void into(ScenarioResult& r) const {
    r.evaluationsPerTick = ms.empty() ? 0 : double(evaluations) / ms.size();
    r.tickMsP50 = percentile(ms, 0.5);
    r.tickMsP99 = percentile(ms, 0.99);
  }
};

ControllerOptions effective(const ScenarioOptions& c) {
  ControllerOptions s = underRules(c.settings, c.rules);
  if (c.speed > 0) applyGameSpeed(s, c.speed);
  return s;
}

// The ring after half a second in the ready stance: guards up, at rest.
WorldState settledState(OfflineMatch& m) {
  m.setPassive(0, true);
  m.setPassive(1, true);
  for (int i = 0; i < 15; ++i) m.tick();
  return m.world().capture();
}

void startTrial(OfflineMatch& m, const WorldState& start) { m.restore(start); }

int handBone(const World& w, int c, int hand) {
  return w.character(c).effectors[w.character(c).effectorIndex(hand == 0 ? "hand_l" : "hand_r")].bone;
}

// Red's controller against a passive blue, trial after trial from the settled ring.
struct SoloTrials {
  OfflineMatch match;
  WorldState start;
  std::mt19937_64 rng;
  std::uniform_real_distribution<double> uniform{0, 1};
  ScenarioResult result;
  TickLog log;
  std::vector<double> times;

  SoloTrials(const ScenarioOptions& c, const char* name)
      : match(c.scene, c.rules, effective(c), effective(c), c.threads), rng(c.seed) {
    start = settledState(match);
    match.setPassive(0, false);
    result.name = name;
  }
  void begin() { match.restore(start); }
  // One control tick of the trial, logged.
  const std::vector<Hit>& tick() {
    const auto& landed = match.tick();
    log.add(match.controller(0).stats());
    return landed;
  }
  void succeed() {
    ++result.successes;
    times.push_back(match.world().time() - start.stepCount * match.world().timestep());
  }
  ScenarioResult finish() {
    result.medianTime = median(times);
    log.into(result);
    return result;
  }
};

}  // namespace

ScenarioOptions scenarioConfig(const Content& content) {
  ScenarioOptions c;
  c.scene = content.scene;
  c.rules = content.rules;
  c.settings = content.controller;
  return c;
}

void applyGameSpeed(ControllerOptions& s, double speed, int controllersInProcess) {
  s.deadlineSeconds = (1.0 / s.tickHz) / speed / std::max(1, controllersInProcess);
  s.evaluationsPerTick = 0;
}

// A point 0.3-0.55 m from the shoulder, in front, not inside the own body or the opponent.
ScenarioResult runReach(const ScenarioOptions& c) {
  SoloTrials t(c, "reach");
  const CharacterDef& red = t.match.world().character(0);
  auto u = [&] { return t.uniform(t.rng); };
  for (int trial = 0; trial < c.trials; ++trial) {
    const int hand = trial % 2;
    const Eigen::Vector3d target = drawReachTarget(red, hand, u);
    t.begin();
    t.match.setCommand(0, BoxerCommand::moveHand(hand, target));
    const int effector = red.effectorIndex(hand == 0 ? "hand_l" : "hand_r");
    for (int tick = 0; tick < kReachTicks; ++tick) {
      t.tick();
      if ((t.match.world().effectorPosition(0, effector) - target).norm() < kReachTolerance) {
        t.succeed();
        break;
      }
    }
    ++t.result.trials;
  }
  return t.finish();
}

// A point on the front of blue's head (a sphere) or torso (a capsule along z), in that
// bone's frame, as a drag onto the opponent gives it. A character faces +x in its own
// frame, so the front (the side facing red) is +x in the bone frame.
Eigen::Vector3d frontSurfacePoint(const BoneDef& bone, double u1, double u2) {
  const double azimuth = (u1 - 0.5) * 1.6;  // +-46 degrees around the front
  if (bone.shape.type == ShapeType::Sphere) {
    const double elevation = (u2 - 0.5) * 1.0;  // +-29 degrees
    return bone.shape.radius * Eigen::Vector3d(std::cos(azimuth) * std::cos(elevation), std::sin(azimuth) * std::cos(elevation),
                                               std::sin(elevation));
  }
  const double z = (u2 - 0.5) * bone.shape.length * 0.8;
  return Eigen::Vector3d(bone.shape.radius * std::cos(azimuth), bone.shape.radius * std::sin(azimuth), z);
}

ScenarioResult runPunch(const ScenarioOptions& c) {
  SoloTrials t(c, "punch");
  const World& world = t.match.world();
  const CharacterDef& blue = world.character(1);
  const double radius = effective(c).punchRadius;
  const double threshold = effective(c).damage.minMomentum;
  std::vector<double> momentum, miss;
  int head = 0, elsewhere = 0;
  for (int trial = 0; trial < c.trials; ++trial) {
    const int hand = trial % 2;
    const bool toHead = t.uniform(t.rng) < 0.5;
    head += toHead;
    const int bone = blue.boneIndex(toHead ? "head" : "torso");
    const double u1 = t.uniform(t.rng), u2 = t.uniform(t.rng);
    const Eigen::Vector3d offset = frontSurfacePoint(blue.bones[bone], u1, u2);
    t.begin();
    t.match.setCommand(0, BoxerCommand::punch(hand, bone, offset));
    const int handB = handBone(world, 0, hand);
    bool landed = false, strayed = false;
    for (int tick = 0; tick < 45 && !landed; ++tick) {
      for (const Hit& h : t.tick()) {
        if (h.attacker != 0 || h.handBone != handB || h.momentum < threshold || landed) continue;
        const Eigen::Vector3d point = world.bonePosition(1, bone) + world.boneRotation(1, bone) * offset;
        const double distance = (h.position - point).norm();
        if (h.defenderBone == bone && distance <= radius) {
          landed = true;
          momentum.push_back(h.momentum);
          miss.push_back(distance);
        } else {
          strayed = true;
        }
      }
    }
    if (landed) t.succeed();
    elsewhere += strayed && !landed;
    ++t.result.trials;
  }
  t.result.extra["head_targets"] = head;
  t.result.extra["median_hit_momentum"] = median(momentum);
  t.result.extra["median_distance_to_point_m"] = median(miss);
  t.result.extra["damaging_hits_elsewhere_only"] = elsewhere;
  return t.finish();
}

ScenarioResult runGuard(const ScenarioOptions& c) {
  // Blue follows a script of commands: punch red's head, alternating hands. Red either
  // guards (its controller, commanded to guard) or holds the ready stance (baseline).
  const ControllerOptions s = effective(c);
  OfflineMatch m(c.scene, c.rules, s, s, c.threads);
  const WorldState start = settledState(m);
  const int redHead = m.world().character(0).boneIndex("head");
  ScenarioResult r;
  r.name = "guard";
  TickLog log;
  int hitsUnguarded = 0, hitsGuarded = 0;
  for (int trial = 0; trial < c.trials; ++trial) {
    for (bool guarded : {false, true}) {
      startTrial(m, start);
      m.setPassive(0, !guarded);
      m.setPassive(1, false);
      m.setCommand(0, BoxerCommand::guard());
      m.setCommand(1, BoxerCommand::punch(trial % 2, redHead));
      bool headHit = false;
      for (int t = 0; t < 36 && !headHit; ++t) {
        for (const Hit& h : m.tick())
          if (h.attacker == 1 && h.region == HitRegion::Head) headHit = true;
        if (guarded) log.add(m.controller(0).stats());
      }
      (guarded ? hitsGuarded : hitsUnguarded) += headHit;
    }
    ++r.trials;
  }
  r.successes = r.trials - hitsGuarded;
  r.extra["head_hits_guarded"] = hitsGuarded;
  r.extra["head_hits_ready_stance"] = hitsUnguarded;
  log.into(r);
  return r;
}

ScenarioResult runDuel(const ScenarioOptions& c) {
  const ControllerOptions s = effective(c);
  ControllerOptions blueSettings = s;
  blueSettings.seed = s.seed + 7;
  OfflineMatch m(c.scene, c.rules, s, blueSettings, c.threads);
  settledState(m);
  m.setPassive(0, false);
  m.setPassive(1, false);
  std::unique_ptr<Commander> commanders[2] = {makeCommander(c.commander, 0, c.seed, 0.8), makeCommander(c.commander, 1, c.seed + 1, 0.8)};
  ScenarioResult r;
  r.name = "duel";
  TickLog log;
  const long ticks = std::lround(c.duelSeconds / m.tickSeconds());
  std::map<std::string, double> commands;
  for (long t = 0; t < ticks; ++t) {
    for (int b = 0; b < 2; ++b) {
      const BoxerCommand cmd = commanders[b]->decide(m.world(), m.tickSeconds());
      m.setCommand(b, cmd);
      commands[std::string(b == 0 ? "red_" : "blue_") + commandName(cmd.type) + "_ticks"] += 1;
    }
    m.tick();
    log.add(m.controller(0).stats());
  }
  r.trials = 1;
  r.extra["red_hits"] = m.hits().count(0);
  r.extra["blue_hits"] = m.hits().count(1);
  r.extra["seconds"] = c.duelSeconds;
  r.extra["committed_share"] = log.ticks ? double(log.committed) / log.ticks : 0;
  for (auto& [k, v] : commands) r.extra[k] = v;
  r.successes = (m.hits().count(0) + m.hits().count(1)) > 0;
  log.into(r);
  return r;
}

ScenarioResult runThroughput(const ScenarioOptions& c) {
  const ControllerOptions s = effective(c);
  OfflineMatch m(c.scene, c.rules, s, s, c.threads);
  settledState(m);
  m.setPassive(0, false);
  m.setPassive(1, true);
  const int blueHead = m.world().character(1).boneIndex("head");
  ScenarioResult r;
  r.name = "throughput";
  TickLog log;
  const int ticks = std::max(30, c.trials * 3);
  double controllerSeconds = 0;
  const auto t0 = Clock::now();
  for (int t = 0; t < ticks; ++t) {
    m.setCommand(0, (t / 30) % 2 ? BoxerCommand::guard() : BoxerCommand::punch(t / 60 % 2, blueHead));
    m.tick();
    log.add(m.controller(0).stats());
    controllerSeconds += m.controller(0).stats().wallSeconds;
  }
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  log.into(r);
  r.trials = ticks;
  r.extra["rollouts_per_s"] = log.evaluations / controllerSeconds;
  r.extra["control_ticks_per_s"] = ticks / wall;

  // Rollout overhead: the same rollouts (this state, the last plan) with costs and
  // hit checks, against just their physics (restore, set targets, step), in one run.
  BoxerController& ctl = m.controller(0);
  const WorldState now = m.world().capture();
  const TargetPlan plan = ctl.plan();
  SceneDef planning = c.scene;
  planning.timestep = 1.0 / s.planning.rateHz;
  planning.solver.iterations = s.planning.solverIterations;
  World physics(planning);
  const int stepsPerTick = physicsStepsPerTick(s.tickHz, 1.0 / s.planning.rateHz);
  std::vector<double> targets(physics.dofCount(0));
  std::vector<double> full, bare;
  for (int rep = 0; rep < 15; ++rep) {
    auto a = Clock::now();
    for (int i = 0; i < 10; ++i) ctl.evaluate(now, {}, plan);
    full.push_back(std::chrono::duration<double>(Clock::now() - a).count() / 10);
    a = Clock::now();
    for (int i = 0; i < 10; ++i) {
      physics.restore(now);
      for (int k = 1; k <= plan.horizonTicks(); ++k) {
        evaluatePlan(plan, k, ctl.lowerLimits(), ctl.upperLimits(), targets);
        physics.setTargets(0, targets);
        for (int st = 0; st < stepsPerTick; ++st) physics.step();
      }
    }
    bare.push_back(std::chrono::duration<double>(Clock::now() - a).count() / 10);
  }
  const double rolloutSeconds = median(full), physicsSeconds = median(bare);
  const double steps = plan.horizonTicks() * stepsPerTick;
  r.extra["rollout_us"] = rolloutSeconds * 1e6;
  r.extra["rollout_physics_us"] = physicsSeconds * 1e6;
  r.extra["rollout_overhead_vs_its_physics"] = rolloutSeconds / physicsSeconds - 1;
  r.extra["physics_steps_per_s"] = steps / physicsSeconds;
  return r;
}

namespace {

class ReachObjective : public Objective {
 public:
  ReachObjective(const ScenarioOptions& c, const WorldState& start, const BoxerCommand& command, const TargetPlan& hold)
      : controller_(c.scene, 0, effective(c), 1), start_(start), plan_(hold) {
    controller_.setCommand(command);
  }
  double cost(const Eigen::VectorXd& knots) override {
    plan_.knots = knots;
    return controller_.evaluate(start_, OpponentModel{}, plan_).cost();
  }

 private:
  BoxerController controller_;
  WorldState start_;
  TargetPlan plan_;
};

}  // namespace

ReachOptions reachSetup(const ScenarioOptions& c) {
  SoloTrials t(c, "reach");
  auto u = [&] { return t.uniform(t.rng); };
  ReachOptions r;
  r.command = BoxerCommand::moveHand(0, drawReachTarget(t.match.world().character(0), 0, u));
  r.settings = effective(c);
  const int knotTicks = std::max(1, static_cast<int>(std::lround(r.settings.horizon * r.settings.tickHz / kSplineKnots)));  // as the MPC
  World w(c.scene);
  w.restore(t.start);
  r.hold = holdPlan(w.targets(0), knotTicks);
  r.start = t.start;
  return r;
}

LandscapeProblem reachLandscape(const ScenarioOptions& c) {
  const ReachOptions r = reachSetup(c);
  LandscapeProblem p;
  p.kind = "boxer-reach";
  p.env = "boxer-reach";
  p.dimension = static_cast<int>(r.hold.knots.size());
  p.center = r.hold.knots;
  p.scale = r.settings.sigma * std::sqrt(static_cast<double>(p.dimension));
  p.makeObjective = [c, r] { return std::make_unique<ReachObjective>(c, r.start, r.command, r.hold); };
  return p;
}

}  // namespace sparring
