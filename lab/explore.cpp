// `sparring-lab explore`: contact-based (or naive) exploration data for LLC training.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <unistd.h>

#include "cli/shared_options.h"
#include "controllers/envs/env_registry.h"
#include "controllers/learning/locomotion_env.h"
#include "controllers/llc/exploration.h"
#include "lab/tools.h"

namespace sparring::lab {

namespace fs = std::filesystem;

void addExploreCommand(CLI::App& app, const std::string& assets, Communicator& comm) {
  auto* cmd = app.add_subcommand("explore", "Exploration data for low-level controllers: contact-based (the LLC paper) or naive random-action episodes");
  static std::string env = "walker2d", method = "contact", out;
  static ExplorationOptions o;
  static int actionRepeat = 0;
  cmd->add_option("--env", env, "An ODE locomotion env (hopper, walker2d, halfcheetah, humanoid)")->capture_default_str();
  cmd->add_option("--method", method, "contact (random states near the ground, 5 steps each) or naive (100-step random episodes from the reset)")
      ->capture_default_str()
      ->check(CLI::IsMember({"contact", "naive"}));
  cmd->add_option("--states", o.tuples, "(state, action, next state) tuples to collect")->capture_default_str()->check(CLI::Range(1L, 100000000L));
  cli::addSeed(*cmd, o.seed, "Seed");
  cli::addThreads(*cmd, o.threads, "Worker threads");
  cmd->add_option("--action-repeat", actionRepeat, "Env steps per action (default: int(1 / dt / 10), about 10 Hz as the paper)")
      ->check(CLI::Range(1, 1000));
  cli::addOut(*cmd, out, "Output file, e.g. data/walker2d-contact.bin");
  cmd->callback([&assets, &comm] {
    EnvOptions options;
    const double dt = makeEnv(env, assets, options)->spec().stepSeconds;  // an unknown env fails here, before any work
    options.actionRepeat = actionRepeat > 0 ? actionRepeat : exploreActionRepeat(dt);
    auto make = [&]() -> std::unique_ptr<LocomotionEnv> {
      std::unique_ptr<Env> e = makeEnv(env, assets, options);
      auto* loco = dynamic_cast<LocomotionEnv*>(e.get());
      if (!loco) throw std::invalid_argument("explore works on the ODE locomotion envs (hopper, walker2d, halfcheetah, humanoid), not '" + env + "'");
      e.release();
      return std::unique_ptr<LocomotionEnv>(loco);
    };
    make();
    if (comm.root() && !fs::path(out).parent_path().empty()) fs::create_directories(fs::path(out).parent_path());
    o.method = method;
    o.actionRepeat = options.actionRepeat;
    const auto start = std::chrono::steady_clock::now();
    auto seconds = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
    const bool tty = isatty(fileno(stderr));
    double lastPrint = -1e9;
    if (comm.size() > 1 && comm.root()) std::fprintf(stderr, "explore: %d ranks share the episodes\n", comm.size());
    const ExplorationData data = explore(env, make, o, [&](long done, long total) {
      const double t = seconds();
      if (!comm.root()) return;
      if (done == 0 || (!tty && t - lastPrint < 5 && done < total)) return;
      lastPrint = t;
      const double rate = done / std::max(t, 1e-9);
      std::fprintf(stderr, "%sexplore %s %s: %ld/%ld tuples  %.0f tuples/s  ETA %.0fs%s", tty ? "\r" : "", env.c_str(), method.c_str(), done,
                   total, rate, (total - done) / std::max(rate, 1e-9), tty ? "   " : "\n");
    }, comm);
    if (!comm.root()) return;  // rank 0 writes the job's data
    if (tty) std::fprintf(stderr, "\n");
    saveExploration(data, out);
    const double wall = seconds();
    std::printf("explore %s %s: %ld tuples (%ld episodes of %d steps, an action every %d env steps = %.3f s) in %.1f s (%.0f tuples/s) -> %s\n",
                env.c_str(), method.c_str(), data.size(), (data.size() + data.stepsPerEpisode - 1) / data.stepsPerEpisode,
                data.stepsPerEpisode, data.actionRepeat, data.stepSeconds, wall, data.size() / std::max(wall, 1e-9), out.c_str());
  });
}

}  // namespace sparring::lab
