// `sparring-lab hlc`: a high-level controller solves a task on raw actions or through
// an LLC: the LLC paper's offline trajectory optimization (cmaes) or its online random
// shooting (shooting). Both write DIR/result.json, the episode the viewer replays.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli/shared_options.h"
#include "controllers/envs/env_registry.h"
#include "controllers/learning/locomotion_env.h"
#include "controllers/learning/policy_file.h"
#include "controllers/llc/llc.h"
#include "controllers/llc/random_shooting.h"
#include "controllers/llc/trajectory_optimization.h"
#include "lab/tools.h"

namespace sparring::lab {

namespace fs = std::filesystem;

void addHlcCommand(CLI::App& app, const std::string& assets) {
  auto* cmd = app.add_subcommand("hlc", "A high-level controller solves a task, on raw actions or through an LLC: DIR/result.json (its return and trajectory)");
  static std::string method = "cmaes", env = "walker2d", task, llcFile, out;
  static HlcEpisode episode;  // both methods' episode, seed and threads
  static TrajectoryOptimization o;
  static RandomShooting shooting;
  static double seconds = 0, horizonSeconds = 5;
  static int actionRepeat = 0;
  static std::string actionSpace = "target";
  cmd->add_option("--method", method,
                  "cmaes: offline sep-CMA-ES over the episode's actions or targets; shooting: online random shooting, "
                  "replanning every step (B3 of the paper)")
      ->capture_default_str()
      ->check(CLI::IsMember({"cmaes", "shooting"}));
  cmd->add_option("--env", env, "An ODE locomotion env")->capture_default_str();
  cmd->add_option("--task", task, "walk, run, walkbwd, balance, standup (default: the env's reward)");
  cmd->add_option("--llc", llcFile, "Act through this LLC (sparring-lab llc writes DIR/llc.json)");
  cmd->add_option("--seconds", seconds, "Episode length (default: 4 s, standup 5 s, as the paper)")->check(CLI::Range(0.1, 1000.0));
  cmd->add_option("--actions", actionSpace,
                  "Raw actions: target angles for the P-controller (the env's) or joint torques (the paper's MuJoCo actions)")
      ->capture_default_str()
      ->check(CLI::IsMember({"target", "torque"}));
  cmd->add_option("--action-repeat", actionRepeat, "Raw actions: env steps per action (default: the LLCs' 10 Hz, 12)")->check(CLI::Range(1, 1000));
  cmd->add_option("--rollouts", shooting.rollouts, "shooting: rollouts per executed step (N)")->capture_default_str()->check(CLI::Range(2, 100000));
  cmd->add_option("--horizon-seconds", horizonSeconds, "shooting: each rollout's length")->capture_default_str()->check(CLI::Range(0.01, 1000.0));
  cmd->add_option("--population", o.population, "cmaes: population")->capture_default_str()->check(CLI::Range(2, 100000));
  cmd->add_option("--iterations", o.iterations, "cmaes: iterations")->capture_default_str()->check(CLI::Range(1, 1000000));
  cli::addSeed(*cmd, episode.seed, "Optimizer seed (the start is the env's reset of --start-seed)");
  cmd->add_option("--start-seed", episode.startSeed, "The fixed start: the env's reset with this seed")->capture_default_str();
  cli::addThreads(*cmd, episode.threads, "Worker threads");
  cli::addOut(*cmd, out, "Result directory");
  cmd->callback([&assets] {
    EnvOptions options;
    options.task = task;
    options.actions = actionSpace;
    if (actionSpace == "torque" && !llcFile.empty()) throw std::invalid_argument("--actions torque is for raw actions; an LLC's actions are its own");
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
    episode.steps = stepsIn(length, spec.stepSeconds);
    o.episode = shooting.episode = episode;
    fs::create_directories(out);
    std::ofstream csv(fs::path(out) / "progress.csv");
    const std::string what = env + (task.empty() ? "" : " " + task) + (llcFile.empty() ? " (raw " + actionSpace + " actions)" : " via " + llcFile);
    double bestReturn = 0, wall = 0;
    int episodeSteps = 0;
    long evaluations = 0;
    std::vector<Eigen::VectorXd> actions;
    if (method == "cmaes") {
      csv << "iteration,best_return,mean_return\n";
      std::fprintf(stderr, "hlc cmaes %s: %d steps of %.3f s, %d variables, population %d x %d iterations\n", what.c_str(), episode.steps,
                   spec.stepSeconds, episode.steps * (horizon > 0 ? targetSize : spec.actions), o.population, o.iterations);
      const TrajectoryResult r = optimizeTrajectory(make, horizon, targetSize, o, [&](int it, double best, double mean) {
        csv << it << "," << best << "," << mean << "\n";
        if (it % 20 == 0 || it == o.iterations) std::fprintf(stderr, "  iteration %d/%d  best return %.3f  mean %.3f\n", it, o.iterations, best, mean);
      });
      bestReturn = r.bestReturn, episodeSteps = r.episodeSteps, evaluations = r.evaluations, wall = r.seconds, actions = r.actions;
    } else {
      shooting.horizon = stepsIn(horizonSeconds, spec.stepSeconds);
      csv << "step,reward,return,best_planned_return\n";
      std::fprintf(stderr, "hlc shooting %s: %d steps of %.3f s, %d rollouts of %d steps each\n", what.c_str(), episode.steps, spec.stepSeconds,
                   shooting.rollouts, shooting.horizon);
      double sum = 0;
      const ShootingResult r = runRandomShooting(make, shooting, [&](int step, double reward, double planned) {
        sum += reward;
        csv << step << "," << reward << "," << sum << "," << planned << "\n";
        csv.flush();
        if (step % 5 == 0 || step == episode.steps)
          std::fprintf(stderr, "  step %d/%d  return %.3f  best planned %.3f\n", step, episode.steps, sum, planned);
      });
      bestReturn = r.totalReturn, episodeSteps = r.episodeSteps, evaluations = r.simulatedSteps, wall = r.seconds, actions = r.actions;
    }
    nlohmann::json trajectory = nlohmann::json::array();
    for (const auto& a : actions) trajectory.push_back(std::vector<double>(a.data(), a.data() + a.size()));
    const nlohmann::json result = {{"format", "sparring-hlc-result"}, {"version", 1}, {"method", method}, {"env", env},
                                   {"task", task.empty() ? "default" : task}, {"llc", options.llc}, {"actions", actionSpace}, {"action_repeat", options.actionRepeat},
                                   {"seed", episode.seed}, {"start_seed", episode.startSeed}, {"steps", episode.steps}, {"episode_steps", episodeSteps},
                                   {"return", bestReturn}, {"evaluations", evaluations}, {"wall_seconds", wall},
                                   {"trajectory", trajectory}};
    writeFileAtomically((fs::path(out) / "result.json").string(), result.dump() + "\n");
    std::printf("hlc %s %s %s%s: return %.4f (%d of %d steps) after %ld %s, %.0f s -> %s\n", method.c_str(), env.c_str(),
                task.empty() ? "default" : task.c_str(), llcFile.empty() ? (actionSpace == "torque" ? " raw torques" : " raw") : " via LLC", bestReturn, episodeSteps, episode.steps,
                evaluations, method == "cmaes" ? "evaluations" : "simulated steps", wall, (fs::path(out) / "result.json").c_str());
  });
}

}  // namespace sparring::lab
