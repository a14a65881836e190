#include "bench/physics.h"

#include <cstdio>
#include <memory>
#include <vector>

#include "engine/reference_motion.h"
#include "engine/world.h"
#include "bench/common.h"
#include "game/content.h"

namespace sparring::bench {

namespace {

// The loop an ODE user would write for the same bodies: filter pairs with a lookup
// table, create contact joints, QuickStep, empty the group. Motors keep the speeds
// last set, so it does strictly less work than World::step().
struct RawOdeLoop {
  World& world;
  std::vector<bool> collides;  // body pair table, same rules as the World's
  int bodies;
  dContact contacts[16];

  explicit RawOdeLoop(World& w) : world(w), bodies(w.bodyCount()) {
    collides.assign(bodies * bodies, true);
    int first = 0;
    for (int c = 0; c < w.characterCount(); ++c) {
      const auto& cd = w.character(c);
      const int n = static_cast<int>(cd.bones.size());
      for (int a = 0; a < n; ++a)
        for (int b = 0; b < n; ++b) collides[(first + a) * bodies + first + b] = cd.bonesCollide(a, b);
      first += n;
    }
  }
  static void near(void* data, dGeomID g1, dGeomID g2) {
    auto* self = static_cast<RawOdeLoop*>(data);
    const int i1 = static_cast<int>(reinterpret_cast<intptr_t>(dGeomGetData(g1))) - 1;
    const int i2 = static_cast<int>(reinterpret_cast<intptr_t>(dGeomGetData(g2))) - 1;
    if (i1 >= 0 && i2 >= 0 && !self->collides[i1 * self->bodies + i2]) return;
    dBodyID b1 = dGeomGetBody(g1), b2 = dGeomGetBody(g2);
    if ((!b1 || dBodyIsKinematic(b1)) && (!b2 || dBodyIsKinematic(b2))) return;
    const auto& p = self->world.def().contact;
    const int n = dCollide(g1, g2, p.maxPerPair, &self->contacts[0].geom, sizeof(dContact));
    for (int k = 0; k < n; ++k) {
      dContact& c = self->contacts[k];
      c.surface = dSurfaceParameters{};
      c.surface.mode = dContactApprox1 | dContactSoftERP | dContactSoftCFM;
      c.surface.mu = p.friction;
      c.surface.soft_erp = p.erp;
      c.surface.soft_cfm = p.cfm;
      dJointAttach(dJointCreateContact(self->world.odeWorld(), self->world.odeContactGroup(), &c), b1, b2);
    }
  }
  void step() {
    dSpaceCollide(world.odeSpace(), this, &near);
    dWorldQuickStep(world.odeWorld(), world.timestep());
    dJointGroupEmpty(world.odeContactGroup());
  }
};

struct PhysicsOptions {
  std::string scene = ContentFiles{}.scene;  // the match scene
  int steps = 600;
  int repeats = 15;
  std::string json;
};

void runPhysics(const PhysicsOptions& o) {
  World world(loadScene(assetPath(o.scene)));
  for (int i = 0; i < 120; ++i) stepReferenceMotion(world);  // into contact-rich motion
  const WorldState start = world.capture();
  std::vector<std::vector<double>> targets(world.characterCount());

  std::vector<double> ours, raw;
  for (int r = 0; r < o.repeats; ++r) {
    // Ours: targets through the API, P-control, contact report.
    world.restore(start);
    auto t0 = Clock::now();
    for (int i = 0; i < o.steps; ++i) stepReferenceMotion(world);
    ours.push_back(secondsSince(t0) / o.steps);
    // Raw: same bodies and motors, bare ODE loop.
    world.restore(start);
    RawOdeLoop loop(world);
    t0 = Clock::now();
    for (int i = 0; i < o.steps; ++i) loop.step();
    raw.push_back(secondsSince(t0) / o.steps);
  }
  const double stepOurs = median(ours), stepRaw = median(raw);

  // Capture + restore, against one 0.6 s rollout of our steps.
  WorldState scratch;
  std::vector<double> cr;
  for (int r = 0; r < o.repeats; ++r) {
    auto t0 = Clock::now();
    for (int i = 0; i < 2000; ++i) {
      world.capture(scratch);
      world.restore(scratch);
    }
    cr.push_back(secondsSince(t0) / 2000);
  }
  const double captureRestore = median(cr);
  const int rolloutSteps = static_cast<int>(0.6 / world.timestep() + 0.5);
  const double rollout = rolloutSteps * stepOurs;

  std::vector<double> clones;
  for (int r = 0; r < o.repeats; ++r) {
    auto t0 = Clock::now();
    auto copy = world.clone();
    clones.push_back(secondsSince(t0));
  }
  const double cloneCost = median(clones);

  std::printf("physics benchmark: %s, %d bodies, %.0f Hz, %d solver iterations (medians of %d runs x %d steps)\n",
              o.scene.c_str(), world.bodyCount(), 1.0 / world.timestep(), world.solverIterations(), o.repeats, o.steps);
  std::printf("  %-34s %10.1f us/step  %9.0f steps/s\n", "sparring World::step (API)", stepOurs * 1e6, 1.0 / stepOurs);
  std::printf("  %-34s %10.1f us/step  %9.0f steps/s\n", "raw ODE loop, same scene", stepRaw * 1e6, 1.0 / stepRaw);
  std::printf("  %-34s %10.1f %%   (goal <= 10 %%)\n", "overhead of our layer", 100 * (stepOurs / stepRaw - 1));
  std::printf("  %-34s %10.2f us       %.2f %% of a 0.6 s rollout (%d steps, goal < 2 %%)\n", "capture + restore",
              captureRestore * 1e6, 100 * captureRestore / rollout, rolloutSteps);
  std::printf("  %-34s %10.1f us\n", "clone", cloneCost * 1e6);
  writeJson(o.json, {{"scene", o.scene},
                     {"step_us", stepOurs * 1e6},
                     {"raw_step_us", stepRaw * 1e6},
                     {"overhead_ratio", stepOurs / stepRaw},
                     {"capture_restore_us", captureRestore * 1e6},
                     {"capture_restore_fraction_of_rollout", captureRestore / rollout},
                     {"clone_us", cloneCost * 1e6}});
}

struct SceneOptions {
  std::string scene = ContentFiles{}.scene;  // the match scene
  double seconds = 10;
};

void runScene(const SceneOptions& o) {
  World world(loadScene(assetPath(o.scene)));
  std::printf("%s: %d characters, %d bodies, %.0f Hz; reference motion for %.0f s of simulated time\n",
              o.scene.c_str(), world.characterCount(), world.bodyCount(), 1.0 / world.timestep(), o.seconds);
  std::printf("%8s %10s %12s %10s %14s %16s\n", "sim s", "steps/s", "x real time", "contacts", "between chars",
              "max approach m/s");
  const int perSecond = static_cast<int>(1.0 / world.timestep() + 0.5);
  const int total = static_cast<int>(o.seconds * perSecond);
  auto t0 = Clock::now();
  int contacts = 0, between = 0;
  double maxApproach = 0;
  for (int i = 1; i <= total; ++i) {
    stepReferenceMotion(world);
    for (const auto& c : world.contacts()) {
      ++contacts;
      if (!c.b.isGround() && c.a.character != c.b.character) {
        ++between;
        maxApproach = std::max(maxApproach, c.approachSpeed);
      }
    }
    if (i % perSecond == 0) {
      const double wall = secondsSince(t0);
      std::printf("%8.1f %10.0f %12.1f %10d %14d %16.2f\n", world.time(), perSecond / wall, 1.0 / wall, contacts,
                  between, maxApproach);
      std::fflush(stdout);
      t0 = Clock::now();
      contacts = between = 0;
      maxApproach = 0;
    }
  }
}

struct RatesOptions {
  std::string scene = ContentFiles{}.scene;  // the match scene
  std::vector<double> rates{30, 60, 120, 240};
  double reference = 960;
  int starts = 8;
};

// Hand positions after one 0.6 s rollout of the reference motion, per start state.
std::vector<Eigen::Vector3d> rolloutHands(const SceneDef& base, double hz, const std::vector<WorldState>& starts,
                                          double* usPerStep) {
  SceneDef def = base;
  def.timestep = 1.0 / hz;
  World w(def);
  std::vector<Eigen::Vector3d> hands;
  const int steps = static_cast<int>(0.6 * hz + 0.5);
  double spent = 0;
  for (const WorldState& s : starts) {
    w.restore(s);
    auto t0 = Clock::now();
    // A controller-like command: from a moving state, go to the ready pose.
    for (int c = 0; c < w.characterCount(); ++c) w.setTargets(c, w.character(c).readyPose);
    for (int i = 0; i < steps; ++i) w.step();
    spent += secondsSince(t0);
    for (int c = 0; c < w.characterCount(); ++c)
      for (int e = 0; e < 2 && e < static_cast<int>(w.character(c).effectors.size()); ++e)
        hands.push_back(w.effectorPosition(c, e));
  }
  *usPerStep = 1e6 * spent / (steps * starts.size());
  return hands;
}

void runRates(const RatesOptions& o) {
  const SceneDef base = loadScene(assetPath(o.scene));
  World w(base);
  std::vector<WorldState> starts;
  for (int k = 0; k < o.starts; ++k) {
    for (int i = 0; i < 45; ++i) stepReferenceMotion(w);
    starts.push_back(w.capture());
  }
  double refCost = 0;
  const auto reference = rolloutHands(base, o.reference, starts, &refCost);
  std::printf("0.6 s rollouts to the ready pose from %d moving states; hand error vs %.0f Hz at the horizon\n",
              o.starts, o.reference);
  std::printf("%8s %12s %16s %16s\n", "rate Hz", "us/step", "ms/0.6s rollout", "median err cm");
  for (double hz : o.rates) {
    double cost = 0;
    const auto hands = rolloutHands(base, hz, starts, &cost);
    std::vector<double> err;
    for (size_t i = 0; i < hands.size(); ++i) err.push_back((hands[i] - reference[i]).norm() * 100);
    std::printf("%8.0f %12.1f %16.2f %16.2f\n", hz, cost, cost * 0.6 * hz / 1000, median(err));
  }
}

}  // namespace

void addRatesCommand(CLI::App& app) {
  auto o = std::make_shared<RatesOptions>();
  auto* cmd = app.add_subcommand("rates", "Accuracy and cost of 0.6 s rollouts (to the ready pose) at several physics rates");
  cmd->add_option("--scene", o->scene, "Scene, relative to the asset directory")->capture_default_str();
  cmd->add_option("--rates", o->rates, "Rates to compare (Hz)")->capture_default_str();
  cmd->add_option("--reference", o->reference, "Reference rate (Hz)")->capture_default_str();
  cmd->add_option("--starts", o->starts, "Start states")->capture_default_str()->check(CLI::Range(1, 1000));
  cmd->callback([o] { runRates(*o); });
}

void addPhysicsCommand(CLI::App& app) {
  auto o = std::make_shared<PhysicsOptions>();
  auto* cmd = app.add_subcommand("physics", "Steps/s of our API vs a raw ODE loop; capture/restore and clone cost");
  cmd->add_option("--scene", o->scene, "Scene, relative to the asset directory")->capture_default_str();
  cmd->add_option("--steps", o->steps, "Steps per timed run")->capture_default_str()->check(CLI::Range(10, 1000000));
  cmd->add_option("--repeats", o->repeats, "Timed runs (the median is reported)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  cmd->add_option("--json", o->json, "Also write the figures to this JSON file");
  cmd->callback([o] { runPhysics(*o); });
}

void addSceneCommand(CLI::App& app) {
  auto o = std::make_shared<SceneOptions>();
  auto* cmd = app.add_subcommand("scene", "Step a scene with the reference motion and print live stats");
  cmd->add_option("--scene", o->scene, "Scene, relative to the asset directory")->capture_default_str();
  cmd->add_option("--seconds", o->seconds, "Simulated seconds")->capture_default_str()->check(CLI::Range(0.1, 36000.0));
  cmd->callback([o] { runScene(*o); });
}

}  // namespace sparring::bench
