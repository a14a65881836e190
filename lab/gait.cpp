// `sparring-lab gait`: FDI-MCTS makes a character walk from nothing and cuts one cycle
// of the gait out (self-imitation locomotion, part 1).
#include "lab/gait.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli/shared_options.h"
#include "controllers/learning/mpi_job.h"
#include "controllers/learning/policy_file.h"
#include "controllers/locomotion/gait_run.h"
#include "engine/json_fields.h"
#include "engine/scene_def.h"

namespace sparring::lab {

namespace fs = std::filesystem;

namespace {


// The lab has no GL: the strip is drawn by the client binary beside it (under xvfb-run
// when there is no display). A failure here is reported, not fatal: the run's files stand.
void recordStrip(const std::string& cycle, const std::string& png, const fs::path& assets) {
  std::error_code ec;
  const fs::path client = fs::read_symlink("/proc/self/exe", ec).parent_path() / "sparring";
  if (ec || !fs::exists(client)) {
    std::fprintf(stderr, "sparring-lab: --record: no client binary beside this one (%s), so no strip\n", client.c_str());
    return;
  }
  auto quote = [](const std::string& t) {
    std::string q = "'";
    for (char c : t) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
  };
  const bool display = std::getenv("DISPLAY") && *std::getenv("DISPLAY");
  const std::string cmd = std::string(display ? "" : "xvfb-run -a -s '-screen 0 960x540x24' ") + quote(client.string()) +
                          " --view " + quote(cycle) + " --strip " + quote(png) + " --assets " + quote(assets.string()) +
                          " --width 960 --height 540 --no-save";
  if (std::system(cmd.c_str()) != 0)
    std::fprintf(stderr, "sparring-lab: --record: the client could not draw the strip (command: %s)\n", cmd.c_str());
}

std::string solverName(const SolverOptions& s) {
  return s.method == SolverOptions::Method::Exact ? "exact" : "quick, " + std::to_string(s.iterations) + " iterations";
}

void writeCsv(const fs::path& file, const std::vector<GaitRow>& rows) {
  std::ostringstream out;
  out << "time_s,speed_mps,position_m,height_m,falls,cost\n";
  char line[160];
  for (const GaitRow& r : rows) {
    std::snprintf(line, sizeof line, "%.4f,%.4f,%.4f,%.4f,%d,%.6g\n", r.time, r.speed, r.position, r.height, r.falls, r.cost);
    out << line;
  }
  writeFileAtomically(file.string(), out.str());
}

}  // namespace

void runGaitSearch(GaitOptions o, const fs::path& assets, bool settleGiven) {
  SceneDef scene = loadGaitScene(assets, o.character);
  if (!settleGiven && o.settle >= o.seconds) o.settle = o.seconds / 3;  // short runs: cut the cycle after a third
  if (o.settle >= o.seconds)
    throw std::invalid_argument("--settle-seconds (" + std::to_string(o.settle) + ") must be less than --seconds (" +
                                std::to_string(o.seconds) + ")");
  if (o.solver == "exact") scene.solver.method = SolverOptions::Method::Exact;
  if (o.solver == "quick") scene.solver.method = SolverOptions::Method::Quick;
  if (o.iterations > 0) scene.solver.iterations = o.iterations;
  fs::create_directories(o.out);
  GaitRunOptions r;
  r.seconds = o.seconds;
  r.settleSeconds = o.settle;
  r.summarySeconds = std::min(60.0, o.seconds - o.settle);
  r.maxCycleFrames = o.maxCycleFrames;
  r.stopAtCycle = o.stopAtCycle;
  if (o.detector == "closure") r.detector = GaitRunOptions::Detector::Closure;
  else if (o.detector != "released") throw std::invalid_argument("--detector: '" + o.detector + "' is not released or closure");
  r.threads = o.threads;
  r.planner.seed = o.seed;
  r.planner.trajectories = o.trajectories;
  r.planner.horizon = o.horizon;
  r.planner.actor.enabled = !o.noActor;
  r.planner.quickPlanning = o.planningSolver == "quick";
  r.planner.planningIterations = o.planningIterations;
  const double rate = 1.0 / scene.timestep;
  if (!o.quiet)
    std::printf("gait: %s, %.0f s simulated at %.0f Hz (%s solver), %d trajectories x %d steps, %d threads, seed %llu -> %s\n",
                o.character.c_str(), o.seconds, rate, solverName(scene.solver).c_str(), o.trajectories, o.horizon, o.threads,
                static_cast<unsigned long long>(o.seed), o.out.c_str());
  long printed = -1;
  const GaitRunResult result = runGait(scene, r, [&](const GaitProgress& p) {
    const long second = static_cast<long>(p.row.time);
    if (o.quiet || second == printed || (second % 5 != 0 && p.row.time + 1e-9 < o.seconds)) return;
    printed = second;
    std::printf("  t %6.1f/%.0f s  x%.2f real time  speed %5.2f m/s  falls %d  best cost %.4g%s\n", p.row.time,
                o.seconds, p.row.time / std::max(p.wallSeconds, 1e-9), p.row.speed, p.row.falls, p.row.cost,
                p.cycleFound ? "  (cycle found)" : "");
    std::fflush(stdout);
  });
  writeCsv(fs::path(o.out) / "gait.csv", result.rows);
  const int frames = result.cycle ? static_cast<int>(result.cycle->frames.size()) : 0;
  if (result.cycle) saveCycle(*result.cycle, (fs::path(o.out) / "cycle.json").string());
  const double sim = result.rows.empty() ? 0 : result.rows.back().time;  // simulated (less than --seconds when stopped at the cycle)
  const FdiMctsTiming& t = result.timing;
  nlohmann::json summary = {
      {"character", o.character},
      {"seconds", o.seconds},
      {"settle_seconds", o.settle},
      {"seed", o.seed},
      {"threads", o.threads},
      {"solver", solverName(scene.solver)},
      {"planning_solver", o.planningSolver == "quick" ? "quick, " + std::to_string(o.planningIterations > 0 ? o.planningIterations : scene.solver.iterations) + " iterations" : solverName(scene.solver)},
      {"rate_hz", rate},
      {"trajectories", o.trajectories},
      {"horizon_steps", o.horizon},
      {"actor", !o.noActor},
      {"cycle_found", result.cycle.has_value()},
      {"cycle_frames", frames},
      {"cycle_seconds", frames / rate},
      {"cycle_found_at_sim_s", result.cycleFoundAtSimSeconds},
      {"cycle_found_at_wall_s", result.cycleFoundAtWallSeconds},
      {"cycle_restarts", result.cycleRestarts},
      {"cycle_detector", o.detector},
      {"cycle_closure_ratio", result.cycleClosureRatio},
      {"falls", result.falls},
      {"summary_window_s", r.summarySeconds},
      {"mean_speed_last_window_mps", result.meanSpeedLastWindow},
      {"falls_last_window", result.fallsLastWindow},
      {"wall_seconds", result.wallSeconds},
      {"real_time_factor", sim / result.wallSeconds},
      {"time_physics_s", t.physics},
      {"time_sampling_s", t.sampling},
      {"time_pruning_s", t.pruning},
      {"time_actor_s", t.actor},
      {"broken_planning_steps", result.brokenSteps},
      {"actor_training_calls", result.actorTrainingCalls},
      {"actor_validation_mse", result.actorValidationLoss},
      {"actor_training_thread_s", result.actorTrainingSeconds},
  };
  writeFileAtomically((fs::path(o.out) / "summary.json").string(), summary.dump(2) + "\n");
  if (o.summaryLine) std::printf("gait %s: cycle %s", o.character.c_str(), result.cycle ? "" : "NOT FOUND");
  if (o.summaryLine && result.cycle)
    std::printf("%d frames (%.2f s), found at %.1f s simulated / %.0f s wall", frames, frames / rate,
                result.cycleFoundAtSimSeconds, result.cycleFoundAtWallSeconds);
  if (o.summaryLine) std::printf("; last %.0f s: mean speed %.2f m/s, %d falls (%d in all); wall %.0f s (x%.2f real time: physics %.0f s, "
              "sampling %.0f s, actor %.0f s)\n",
              r.summarySeconds, result.meanSpeedLastWindow, result.fallsLastWindow, result.falls, result.wallSeconds,
              sim / result.wallSeconds, t.physics, t.sampling, t.actor);
  if (result.cycle && !o.record.empty()) recordStrip((fs::path(o.out) / "cycle.json").string(), o.record, assets);
  if (!result.cycle)
    throw std::runtime_error("no gait cycle was found within " + std::to_string(static_cast<int>(o.seconds)) +
                             " s (the run's gait.csv and summary.json are in " + o.out + ")");
}

namespace {

// K independent searches, one per rank (seeds seed .. seed + K - 1); rank 0 collects.
void runJob(GaitOptions o, const fs::path& assets, bool settleGiven, Communicator& comm) {
  const fs::path job = o.out;
  const uint64_t firstSeed = o.seed;
  o.seed = firstSeed + comm.rank();
  o.out = (job / ("seed-" + std::to_string(o.seed))).string();
  o.quiet = o.quiet || !comm.root();  // rank 0's progress stands for the job's
  o.summaryLine = comm.root();
  if (!o.record.empty() && !comm.root()) o.record.clear();
  if (comm.root())
    std::printf("gait: %d searches (seeds %llu-%llu), one per rank, into %s\n", comm.size(), static_cast<unsigned long long>(firstSeed),
                static_cast<unsigned long long>(firstSeed + comm.size() - 1), job.c_str());
  try {
    runGaitSearch(o, assets, settleGiven);
  } catch (const std::runtime_error& e) {  // no cycle: a result of this search, not of the job
    if (!fs::exists(fs::path(o.out) / "summary.json")) throw;
    std::fprintf(stderr, "gait: seed %llu: %s\n", static_cast<unsigned long long>(o.seed), e.what());
  }
  double barrier = 0;
  comm.sum(&barrier, 1);  // every search has written its files
  if (!comm.root()) return;
  nlohmann::json searches = nlohmann::json::array();
  std::string best;
  double bestAt = INFINITY;
  for (int r = 0; r < comm.size(); ++r) {
    const fs::path dir = job / ("seed-" + std::to_string(firstSeed + r));
    const std::string file = (dir / "summary.json").string();
    nlohmann::json summary = nlohmann::json::parse(JsonField::readFile(file));
    summary["dir"] = dir.string();
    if (summary.value("cycle_found", false) && summary.value("cycle_found_at_sim_s", INFINITY) < bestAt)
      bestAt = summary["cycle_found_at_sim_s"], best = (dir / "cycle.json").string();
    std::printf("  seed %llu: %s\n", static_cast<unsigned long long>(firstSeed + r),
                summary.value("cycle_found", false) ? ("cycle of " + std::to_string(summary.value("cycle_frames", 0)) + " frames at " +
                                                       std::to_string(summary.value("cycle_found_at_sim_s", 0.0)) + " s simulated").c_str()
                                                    : "no cycle");
    searches.push_back(summary);
  }
  nlohmann::json out = {{"format", "sparring-gait-job"}, {"version", 1}, {"character", o.character}, {"searches", searches},
                        {"cycle", best.empty() ? nlohmann::json() : nlohmann::json(best)}};
  writeFileAtomically((job / "job.json").string(), out.dump(2) + "\n");
  if (best.empty()) throw JobFinishedError("none of the " + std::to_string(comm.size()) + " searches found a gait cycle (" + (job / "job.json").string() + ")");
  fs::copy_file(best, job / "cycle.json", fs::copy_options::overwrite_existing);
  std::printf("gait job: %s is the cycle found first (%.1f s simulated)\n", (job / "cycle.json").c_str(), bestAt);
}

}  // namespace

void addGaitCommand(CLI::App& app, const std::string& assets, Communicator& comm) {
  auto* cmd = app.add_subcommand("gait", "FDI-MCTS makes a character walk from nothing; writes gait.csv, cycle.json, summary.json");
  static GaitOptions o;
  cmd->add_option("--character", o.character, "A character with a gait scene (scenes/NAME.json): wolf, orc, mech")->required();
  cmd->add_option("--seconds", o.seconds, "Simulated seconds")->capture_default_str()->check(CLI::Range(1.0, 36000.0));
  cmd->add_option("--settle-seconds", o.settle, "Simulated seconds before the cycle is cut out")->capture_default_str()->check(CLI::Range(0.0, 36000.0));
  cli::addSeed(*cmd, o.seed, "Planner seed");
  cli::addThreads(*cmd, o.threads, "Worker threads for the rollouts");
  cmd->add_option("--trajectories", o.trajectories, "Trajectories per control step")->capture_default_str()->check(CLI::Range(2, 4096));
  cmd->add_option("--horizon", o.horizon, "Planning horizon in control steps")->capture_default_str()->check(CLI::Range(1, 600));
  cmd->add_option("--max-cycle-frames", o.maxCycleFrames, "A cycle recording this long without a repeat starts over")->capture_default_str()->check(CLI::Range(11, 100000));
  cmd->add_option("--solver", o.solver, "Override the scene's solver: exact (dWorldStep) or quick (QuickStep)")->check(CLI::IsMember({"exact", "quick"}));
  cmd->add_option("--iterations", o.iterations, "Override the scene's QuickStep iterations")->check(CLI::Range(1, 500));
  cmd->add_option("--planning-solver", o.planningSolver,
                  "The planning rollouts' solver only: exact or quick (QuickStep; the executed step keeps the scene's)")
      ->check(CLI::IsMember({"exact", "quick"}));
  cmd->add_option("--planning-iterations", o.planningIterations, "QuickStep iterations of the planning rollouts")->check(CLI::Range(1, 500));
  cmd->add_option("--record", o.record, "After the run, draw six snapshots across the cycle into this PNG (needs the client)");
  cmd->add_flag("--no-actor", o.noActor, "Do not train or use the online actor network");
  cmd->add_flag("--stop-at-cycle", o.stopAtCycle, "End the run as soon as the cycle is cut out (--seconds becomes a budget)");
  cmd->add_option("--detector", o.detector,
                  "How the cycle is cut: released (the first frame whose end effectors match the first's) or closure (the "
                  "window of the gait that closes best, over bone orientations, spins and end effectors)")
      ->capture_default_str()->check(CLI::IsMember({"released", "closure"}));
  cmd->add_flag("--quiet", o.quiet, "No progress lines");
  cli::addOut(*cmd, o.out, "Run directory");
  cmd->callback([&assets, cmd, &comm] {
    if (comm.size() == 1) return runGaitSearch(o, assets, cmd->count("--settle-seconds") > 0);
    runJob(o, assets, cmd->count("--settle-seconds") > 0, comm);
  });
}

}  // namespace sparring::lab
