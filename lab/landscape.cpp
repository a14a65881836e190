// `sparring-lab landscape`: look at a movement-optimization landscape (Publication IV):
// a random 2D slice around a point, a 1D sweep of the pendulum's gain, and the
// Hessian's conditioning, with the switches of the paper's contrasts (horizon, torque
// or target-angle actions, early termination).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "cli/shared_options.h"
#include "controllers/landscape/hessian.h"
#include "controllers/landscape/objective.h"
#include "controllers/landscape/slice.h"
#include "controllers/learning/policy_file.h"  // writeFileAtomically
#include "lab/tools.h"
#include "game/content.h"
#include "game/scenarios.h"

namespace sparring::lab {

namespace fs = std::filesystem;

namespace {

struct LandscapeOptions {
  std::string env, policy, out, task, actions = "target", earlyTermination = "on", character, reference;
  int horizon = 0, episodes = 0, grid = 200, threads = 0, hessianCoords = 0;
  double range = 1, hessianStep = 1e-2;
  uint64_t seed = 1;
  bool hessian = false, noSlice = false, noPlot = false;
};

using Clock = std::chrono::steady_clock;  // progress and wall time only; the simulation never reads it

double secondsSince(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

std::string number(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

LandscapeProblem buildProblem(const LandscapeOptions& o, const EpisodeOptions& s) {
  if (s.env == "boxer-reach") {
    if (!o.policy.empty()) throw std::invalid_argument("boxer-reach is a trajectory (the MPC's spline): no --policy");
    ScenarioOptions c = scenarioConfig(loadContent({}, s.assets));
    c.seed = s.seed;
    c.threads = 1;
    return reachLandscape(c);
  }
  if (o.policy.empty()) return trajectoryProblem(s);
  if (o.policy == "linear") return s.env == "pendulum" ? pendulumGainProblem(s) : linearPolicyProblem(s);
  return policyFileProblem(s, o.policy);
}

void writeSlice(const fs::path& dir, const Grid& g) {
  std::ostringstream csv, dat;
  csv << "x,y,cost\n";
  for (int i = 0; i < g.size; ++i) {
    for (int j = 0; j < g.size; ++j) {
      csv << number(g.coordinate(i)) << ',' << number(g.coordinate(j)) << ',' << number(g.cost(i, j)) << '\n';
      dat << number(g.coordinate(i)) << ' ' << number(g.coordinate(j)) << ' ' << number(g.cost(i, j)) << '\n';
    }
    dat << '\n';  // gnuplot's grid rows
  }
  writeFileAtomically((dir / "landscape.csv").string(), csv.str());
  writeFileAtomically((dir / "landscape.dat").string(), dat.str());
}

void plotSlice(const fs::path& dir, const std::string& title) {
  const std::string data = gnuplotQuoted((dir / "landscape.dat").string());
  std::ostringstream s;
  s << "set terminal pngcairo size 900,800 noenhanced\nset title " << gnuplotQuoted(title) << "\n"
    << "set xlabel 'direction 1'\nset ylabel 'direction 2'\nset palette rgbformulae 33,13,10\n"
    << "set output " << gnuplotQuoted((dir / "contour.png").string()) << "\n"
    << "set view map\nset contour base\nset cntrparam levels 20\nset cntrlabel onecolor\nunset key\n"
    << "splot " << data << " using 1:2:3 with pm3d, " << data << " using 1:2:3 with lines nosurface lc rgb 'black'\n"
    << "unset contour\nset view 55,30\nset output " << gnuplotQuoted((dir / "surface.png").string()) << "\n"
    << "set zlabel 'cost' rotate\nset pm3d at s\nsplot " << data << " using 1:2:3 with pm3d\n";
  runGnuplot(s.str());
}

void writeCurve(const fs::path& dir, double lo, double hi, const std::vector<double>& cost) {
  std::ostringstream csv;
  csv << "theta,cost\n";
  const int n = static_cast<int>(cost.size());
  for (int i = 0; i < n; ++i) csv << number(lo + (hi - lo) * i / (n - 1)) << ',' << number(cost[i]) << '\n';
  writeFileAtomically((dir / "curve.csv").string(), csv.str());
}

void plotCurve(const fs::path& dir, const std::string& title, double optimum) {
  std::ostringstream s;
  s << "set terminal pngcairo size 900,600 noenhanced\nset output " << gnuplotQuoted((dir / "curve.png").string()) << "\n"
    << "set title " << gnuplotQuoted(title) << "\nset grid\nset datafile separator ','\nset key top left\n"
    << "set xlabel 'theta (torque = theta * angle)'\nset ylabel 'cost: mean sum of angle^2 + torque^2'\n"
    << "set arrow from " << optimum << ", graph 0 to " << optimum << ", graph 1 nohead dt 2 lc rgb 'red'\n"
    << "plot " << gnuplotQuoted((dir / "curve.csv").string()) << " using 1:2 every ::1 with lines lw 2 title 'cost', "
    << "1/0 dt 2 lc rgb 'red' title 'best theta = " << number(optimum) << "'\n";
  runGnuplot(s.str());
}

void writeHessian(const fs::path& dir, const HessianReport& h, bool plot, const std::string& title) {
  std::ostringstream m, e;
  for (int i = 0; i < h.matrix.rows(); ++i) {
    for (int j = 0; j < h.matrix.cols(); ++j) m << (j ? "," : "") << number(h.matrix(i, j));
    m << '\n';
  }
  e << "index,eigenvalue\n";
  for (int i = 0; i < h.eigenvalues.size(); ++i) e << i << ',' << number(h.eigenvalues[i]) << '\n';
  writeFileAtomically((dir / "hessian.csv").string(), m.str());
  writeFileAtomically((dir / "eigenvalues.csv").string(), e.str());
  if (!plot) return;
  std::ostringstream s;
  s << "set terminal pngcairo size 800,750 noenhanced\nset output " << gnuplotQuoted((dir / "hessian.png").string()) << "\n"
    << "set title " << gnuplotQuoted(title) << "\nset datafile separator ','\nset size ratio -1\n"
    << "set xrange [-0.5:" << h.matrix.rows() - 0.5 << "]\nset yrange [" << h.matrix.rows() - 0.5 << ":-0.5]\n"
    << "set palette defined (-1 'blue', 0 'white', 1 'red')\n"
    << "m = " << h.matrix.cwiseAbs().maxCoeff() << "\nset cbrange [-(m > 0 ? m : 1):(m > 0 ? m : 1)]\n"
    << "plot " << gnuplotQuoted((dir / "hessian.csv").string()) << " matrix with image notitle\n";
  runGnuplot(s.str());
}

void run(const LandscapeOptions& o, const std::string& assets) {
  if (o.earlyTermination != "on" && o.earlyTermination != "off")
    throw std::invalid_argument("--early-termination is on or off, not '" + o.earlyTermination + "'");
  if (o.noSlice && !o.hessian) throw std::invalid_argument("--no-slice without --hessian leaves nothing to do");
  if (!o.noPlot) requireGnuplot("landscape (or pass --no-plot)");
  EpisodeOptions s;
  s.env = o.env;
  s.assets = assets;
  s.options.task = o.task.empty() && o.env == "pendulum" ? "thesis" : o.task;  // the thesis' cost is the pendulum's default here
  s.options.actions = o.actions;
  s.options.character = o.character;
  s.options.reference = o.reference.empty() ? "" : fs::absolute(o.reference).string();
  s.options.termination = "none";  // imitate: early termination here means falls (no curriculum to follow)
  s.horizon = o.horizon;
  s.episodes = o.episodes > 0 ? o.episodes : (o.policy.empty() ? 1 : o.policy == "linear" && o.env == "pendulum" ? 20 : 10);
  s.seed = o.seed;
  s.earlyTermination = o.earlyTermination == "on";
  if (s.env.empty() && (o.policy.empty() || o.policy == "linear")) throw std::invalid_argument("--env is needed (or a policy file to take it from)");
  const LandscapeProblem p = buildProblem(o, s);  // a policy file brings its env, character and reference
  const int threads = o.threads > 0 ? o.threads : std::max(1u, std::thread::hardware_concurrency());
  RolloutPool pool(threads);
  fs::create_directories(o.out);
  const fs::path dir(o.out);

  nlohmann::json summary = {{"format", "sparring-landscape"}, {"version", 1}, {"env", p.env}, {"kind", p.kind},
                            {"task", s.options.task.empty() ? "default" : s.options.task}, {"actions", s.options.actions},
                            {"early_termination", s.earlyTermination}, {"episodes", s.episodes}, {"seed", s.seed},
                            {"dimension", p.dimension}, {"scale", p.scale}, {"threads", threads}};
  summary["horizon"] = p.horizon > 0 ? nlohmann::json(p.horizon) : nlohmann::json("the MPC's (0.6 s)");
  if (!o.policy.empty() && o.policy != "linear") summary["policy"] = fs::absolute(o.policy).string();
  const std::string what = p.env + " " + p.kind + (s.options.actions == "torque" ? ", torque actions" : "") +
                           (s.earlyTermination ? "" : ", no early termination") + (p.kind == "boxer-reach" ? std::string() : ", T = " + summary["horizon"].dump());
  std::fprintf(stderr, "landscape: %s, %d parameters, %d episode(s) per point, %d thread(s)\n", what.c_str(), p.dimension,
               s.episodes, threads);
  const auto start = Clock::now();
  long evaluations = 0;

  if (p.dimension == 1 && !o.noSlice) {
    const int points = o.grid;
    const double lo = -o.range, hi = o.range;
    const std::vector<double> cost = evaluateLine(p, lo, hi, points, pool);
    evaluations += points;
    const int best = static_cast<int>(std::min_element(cost.begin(), cost.end()) - cost.begin());
    const double optimum = lo + (hi - lo) * best / (points - 1);
    writeCurve(dir, lo, hi, cost);
    summary["sweep"] = {{"points", points}, {"from", lo}, {"to", hi}, {"local_minima", countLocalMinima(cost)}};
    summary["optimum"] = optimum;
    summary["optimum_cost"] = cost[best];
    std::printf("best theta %.4g (cost %.6g) over [%g, %g], %d points, %d local minima\n", optimum, cost[best], lo, hi,
                points, countLocalMinima(cost));
    if (!o.noPlot) plotCurve(dir, what, optimum);
  } else if (!o.noSlice) {
    const SliceDirections d = randomDirections(p.dimension, p.scale, mixSeed(o.seed, 0xD1));
    auto lastReport = Clock::now();
    const Grid g = evaluateSlice(p, d, o.grid, o.range, pool, [&](int done, int total) {
      if (secondsSince(lastReport) < 5 && done < total) return;
      lastReport = Clock::now();
      const double t = secondsSince(start);
      std::fprintf(stderr, "  row %d/%d, %.0f s, %.0f points/s\n", done, total, t, done * double(total) / std::max(t, 1e-9));
    });
    evaluations += static_cast<long>(g.size) * g.size;
    writeSlice(dir, g);
    const int c = g.size / 2;
    summary["slice"] = {{"grid", g.size}, {"range", g.range}, {"min_cost", g.cost.minCoeff()}, {"max_cost", g.cost.maxCoeff()},
                        {"center_cost", g.size % 2 ? g.cost(c, c) : NAN}, {"local_minima", countLocalMinima(g.cost)},
                        {"directions_seed", mixSeed(o.seed, 0xD1)}};
    std::printf("slice %dx%d: cost %.6g .. %.6g, %d local minima\n", g.size, g.size, g.cost.minCoeff(), g.cost.maxCoeff(),
                countLocalMinima(g.cost));
    if (!o.noPlot) plotSlice(dir, what);
  }

  if (o.hessian) {
    HessianOptions hs;
    hs.coordinates = o.hessianCoords;
    hs.step = o.hessianStep;
    hs.seed = mixSeed(o.seed, 0x4E55);
    const HessianReport h = finiteDifferenceHessian(p, p.center, hs, pool);
    evaluations += h.evaluations;
    writeHessian(dir, h, !o.noPlot, what + ": Hessian");
    summary["hessian"] = {{"coordinates", static_cast<int>(h.coordinates.size())}, {"all_coordinates", h.coordinates.size() == size_t(p.dimension)},
                          {"step", h.step}, {"kappa", std::isfinite(h.conditionNumber) ? nlohmann::json(h.conditionNumber) : nlohmann::json("inf")},
                          {"diagonal_share", h.diagonalShare},
                          {"spread_to_median", std::isfinite(h.spreadToMedian) ? nlohmann::json(h.spreadToMedian) : nlohmann::json("inf")}, {"negative_eigenvalues", h.negativeEigenvalues},
                          {"min_eigenvalue", h.eigenvalues.minCoeff()}, {"max_eigenvalue", h.eigenvalues.maxCoeff()},
                          {"evaluations", h.evaluations}};
    std::printf("hessian over %zu parameters: kappa %.4g, max/median |eigenvalue| %.4g, diagonal share %.3f, %d negative eigenvalues\n",
                h.coordinates.size(), h.conditionNumber, h.spreadToMedian, h.diagonalShare, h.negativeEigenvalues);
  }
  const double wall = secondsSince(start);
  summary["evaluations"] = evaluations;
  summary["rollouts"] = evaluations * s.episodes;
  summary["wall_seconds"] = wall;
  summary["rollouts_per_s"] = evaluations * s.episodes / std::max(wall, 1e-9);
  writeFileAtomically((dir / "summary.json").string(), summary.dump(2) + "\n");
  std::printf("%ld evaluations (%ld rollouts) in %.1f s, %.0f rollouts/s; wrote %s\n", evaluations, evaluations * s.episodes,
              wall, evaluations * s.episodes / std::max(wall, 1e-9), (dir / "summary.json").c_str());
}

}  // namespace

void addLandscapeCommand(CLI::App& app, const std::string& assets) {
  auto* cmd = app.add_subcommand("landscape", "Optimization landscapes: a random 2D slice, the pendulum gain sweep, the Hessian");
  static LandscapeOptions o;
  cmd->add_option("--env", o.env, "Environment (pendulum, hopper, walker2d, halfcheetah, humanoid, imitate, boxer-reach: the MPC's reach task; a policy file names its own)");
  cmd->add_option("--policy", o.policy,
                  "Policy optimization: 'linear' (pendulum: torque = theta * angle, a 1D sweep) or a policy.json (its weights). "
                  "Without it: trajectory optimization (the whole action sequence)");
  cli::addOut(*cmd, o.out, "Output directory");
  cmd->add_option("--horizon", o.horizon, "Episode length in steps (0: the env's)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--episodes", o.episodes, "Episodes per point, with fixed seeds (default 1 for trajectories, 10 for policies, 20 for the pendulum gain)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--grid", o.grid, "Points per side of the slice (or of the 1D sweep)")->capture_default_str()->check(CLI::Range(3, 2000));
  cmd->add_option("--range", o.range, "Slice coordinates from -R to R (the pendulum sweep: theta from -R to R)")->capture_default_str()
      ->check(CLI::PositiveNumber);
  cli::addSeed(*cmd, o.seed, "Seed of the directions and the episodes");
  cli::addThreads(*cmd, o.threads, "Worker threads (0: all cores)", 0);
  cmd->add_option("--task", o.task, "pendulum: thesis (cost sum of angle^2 + torque^2, the default here) or default (Gymnasium's)");
  cmd->add_option("--actions", o.actions, "ODE envs: target (target angles) or torque (joint torques)")->capture_default_str()
      ->check(CLI::IsMember({"target", "torque"}));
  cmd->add_option("--early-termination", o.earlyTermination, "on: a fall ends the episode; off: the actions play on")
      ->capture_default_str()->check(CLI::IsMember({"on", "off"}));
  cmd->add_option("--character", o.character, "imitate: the character");
  cmd->add_option("--reference", o.reference, "imitate: the cycle file");
  cmd->add_flag("--hessian", o.hessian, "Also the Hessian at the centre (finite differences): eigenvalues, kappa, diagonal share");
  cmd->add_option("--hessian-coords", o.hessianCoords, "The Hessian over K random parameters (0: all)")->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--hessian-step", o.hessianStep, "Finite-difference step, in typical parameter elements")->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--no-slice", o.noSlice, "Skip the slice (only the Hessian)");
  cmd->add_flag("--no-plot", o.noPlot, "Write the data only (no gnuplot)");
  cmd->callback([&assets] { run(o, assets); });
}

}  // namespace sparring::lab
