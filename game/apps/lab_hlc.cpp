// `sparring-lab hlc`: a high-level controller solves a task on raw actions or through
// an LLC (the LLC paper's offline trajectory optimization).
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "controllers/learning/locomotion_env.h"
#include "controllers/learning/policy_file.h"
#include "controllers/llc/llc.h"
#include "controllers/llc/trajectory_optimization.h"
#include "game/apps/lab_tools.h"

namespace sparring::lab {

namespace fs = std::filesystem;

void addHlcCommand(CLI::App& app, const std::string& assets) {
  auto* cmd = app.add_subcommand("hlc", "A high-level controller solves a task, on raw actions or through an LLC: DIR/result.json (its return and trajectory)");
  static std::string method = "cmaes", env = "walker2d", task, llcFile, out;
  static TrajectoryOptimization o;
  static double seconds = 0;
  static int actionRepeat = 0;
  cmd->add_option("--method", method, "cmaes: offline sep-CMA-ES over the episode's actions or targets (B3 of the paper)")
      ->capture_default_str()
      ->check(CLI::IsMember({"cmaes"}));
  cmd->add_option("--env", env, "An ODE locomotion env")->capture_default_str();
  cmd->add_option("--task", task, "walk, run, walkbwd, balance, standup (default: the env's reward)");
  cmd->add_option("--llc", llcFile, "Act through this LLC (sparring-lab llc writes DIR/llc.json)");
  cmd->add_option("--seconds", seconds, "Episode length (default: 4 s, standup 5 s, as the paper)")->check(CLI::Range(0.1, 1000.0));
  cmd->add_option("--action-repeat", actionRepeat, "Raw actions: env steps per action (default: the LLCs' 10 Hz, 12)")->check(CLI::Range(1, 1000));
  cmd->add_option("--population", o.population, "Population")->capture_default_str()->check(CLI::Range(2, 100000));
  cmd->add_option("--iterations", o.iterations, "Iterations")->capture_default_str()->check(CLI::Range(1, 1000000));
  cmd->add_option("--seed", o.seed, "Optimizer seed (the start is the env's reset of --start-seed)")->capture_default_str();
  cmd->add_option("--start-seed", o.startSeed, "The fixed start: the env's reset with this seed")->capture_default_str();
  cmd->add_option("--threads", o.threads, "Worker threads")->capture_default_str()->check(CLI::Range(1, 64));
  cmd->add_option("--out", out, "Result directory")->required();
  cmd->callback([&assets] {
    EnvOptions options;
    options.task = task;
    options.llc = llcFile.empty() ? "" : fs::absolute(llcFile).lexically_normal().string();
    int horizon = 0, targetSize = 0;
    if (!llcFile.empty()) {
      const Llc llc = loadLlc(options.llc);
      horizon = llc.horizon, targetSize = llc.observations();
      if (actionRepeat > 0 && actionRepeat != llc.actionRepeat)
        throw std::invalid_argument(llcFile + " controls every " + std::to_string(llc.actionRepeat) + " env steps, not every " + std::to_string(actionRepeat));
    } else {
      const auto probe = makeEnv(env, assets, options);
      if (!dynamic_cast<LocomotionEnv*>(probe.get()))
        throw std::invalid_argument("hlc works on the ODE locomotion envs (hopper, walker2d, halfcheetah, humanoid), not '" + env + "'");
      options.actionRepeat = actionRepeat > 0 ? actionRepeat : exploreActionRepeat(probe->spec().stepSeconds);
    }
    auto make = [&] { return makeEnv(env, assets, options); };
    const EnvSpec spec = make()->spec();  // a bad env, task or LLC fails here, before any work
    const double length = seconds > 0 ? seconds : task == "standup" ? 5.0 : 4.0;
    o.steps = std::max(1, static_cast<int>(length / spec.stepSeconds + 1e-9));
    fs::create_directories(out);
    std::ofstream csv(fs::path(out) / "progress.csv");
    csv << "iteration,best_return,mean_return\n";
    std::fprintf(stderr, "hlc cmaes %s%s%s: %d steps of %.3f s, %d variables, population %d x %d iterations\n", env.c_str(),
                 task.empty() ? "" : (" " + task).c_str(), llcFile.empty() ? " (raw actions)" : (" via " + llcFile).c_str(), o.steps,
                 spec.stepSeconds, o.steps * (horizon > 0 ? targetSize : spec.actions), o.population, o.iterations);
    const TrajectoryResult r = optimizeTrajectory(make, horizon, targetSize, o, [&](int it, double best, double mean) {
      csv << it << "," << best << "," << mean << "\n";
      if (it % 20 == 0 || it == o.iterations) {
        std::fprintf(stderr, "  iteration %d/%d  best return %.3f  mean %.3f\n", it, o.iterations, best, mean);
      }
    });
    nlohmann::json trajectory = nlohmann::json::array();
    for (const auto& a : r.actions) trajectory.push_back(std::vector<double>(a.data(), a.data() + a.size()));
    const nlohmann::json result = {{"format", "sparring-hlc-result"}, {"version", 1}, {"method", method}, {"env", env},
                                   {"task", task.empty() ? "default" : task}, {"llc", options.llc}, {"action_repeat", options.actionRepeat},
                                   {"seed", o.seed}, {"start_seed", o.startSeed}, {"steps", o.steps}, {"episode_steps", r.episodeSteps},
                                   {"return", r.bestReturn}, {"evaluations", r.evaluations}, {"wall_seconds", r.seconds},
                                   {"trajectory", trajectory}};
    writeFileAtomically((fs::path(out) / "result.json").string(), result.dump() + "\n");
    std::printf("hlc cmaes %s %s%s: return %.4f (%d of %d steps) after %ld evaluations, %.0f s -> %s\n", env.c_str(),
                task.empty() ? "default" : task.c_str(), llcFile.empty() ? " raw" : " via LLC", r.bestReturn, r.episodeSteps, o.steps,
                r.evaluations, r.seconds, (fs::path(out) / "result.json").c_str());
  });
}

}  // namespace sparring::lab
