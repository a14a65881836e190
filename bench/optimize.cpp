#include "bench/optimize.h"

#include <cstdio>
#include <memory>
#include <sstream>

#include "cli/shared_options.h"
#include "controllers/minimize.h"
#include "controllers/test_functions.h"
#include "bench/common.h"

namespace sparring::bench {

namespace {

struct OptimizeOptions {
  std::string function = "sphere", optimizer = "cmaes", json;
  int dim = 10, seeds = 1, restarts = -1, population = 0;
  uint64_t seed = 1;
  double target = 1e-8, sigma = 0.5;
  long maxEvals = 0;
  bool active = false;
  double eigenGap = OptimizerOptions{}.eigenGapMultiplier;
};

void runOptimize(const OptimizeOptions& o) {
  const TestFunction fn = parseTestFunction(o.function);
  MinimizeOptions s;
  s.kind = parseOptimizerKind(o.optimizer);
  s.options.targetFitness = o.target;
  s.options.maxEvaluations = o.maxEvals > 0 ? o.maxEvals : 2000L * o.dim * o.dim + 200000L;
  s.options.populationSize = o.population;
  s.options.activeCovariance = o.active;
  s.options.eigenGapMultiplier = o.eigenGap;
  s.x0 = fn == TestFunction::Rosenbrock ? Eigen::VectorXd::Zero(o.dim) : Eigen::VectorXd::Ones(o.dim);
  s.sigma0 = o.sigma;
  s.restarts = o.restarts >= 0 ? o.restarts : (fn == TestFunction::Rastrigin ? 9 : 0);
  if (fn == TestFunction::Rastrigin) s.restartLow = -1, s.restartHigh = 1;

  std::printf("%s n=%d, %s, x0=%s, sigma0=%g, target %g%s\n", o.function.c_str(), o.dim, o.optimizer.c_str(),
              fn == TestFunction::Rosenbrock ? "0" : "1", o.sigma, o.target,
              s.restarts ? (", IPOP restarts " + std::to_string(s.restarts)).c_str() : "");
  std::printf("%6s %12s %12s %8s %6s %8s %10s %s\n", "seed", "evaluations", "final f", "gens", "runs", "lambda",
              "us/gen", "stop");
  std::vector<double> evals, usPerGen;
  int solved = 0;
  nlohmann::json runs = nlohmann::json::array();
  for (int i = 0; i < o.seeds; ++i) {
    s.options.seed = o.seed + i;
    auto r = minimize([fn](const Eigen::Ref<const Eigen::VectorXd>& x) { return evaluate(fn, x); }, s);
    const double us = 1e6 * r.optimizerSeconds / std::max<long>(1, r.generations);
    std::printf("%6llu %12ld %12.3g %8ld %6d %8d %10.2f %s\n", static_cast<unsigned long long>(s.options.seed),
                r.evaluations, r.bestFitness, r.generations, r.runs, r.finalPopulation, us,
                stopReasonName(r.lastStop));
    std::fflush(stdout);
    const bool ok = r.bestFitness <= o.target;
    solved += ok;
    if (ok) evals.push_back(static_cast<double>(r.evaluations));
    usPerGen.push_back(us);
    runs.push_back({{"seed", s.options.seed}, {"evaluations", r.evaluations}, {"final_f", r.bestFitness},
                    {"generations", r.generations}, {"runs", r.runs}, {"us_per_generation", us},
                    {"reached_target", ok}});
  }
  std::printf("solved %d/%d; median evaluations to target %.0f; median %.2f us per generation\n", solved, o.seeds,
              median(evals), median(usPerGen));
  writeJson(o.json, {{"function", o.function}, {"dim", o.dim}, {"optimizer", o.optimizer}, {"target", o.target},
                     {"solved", solved}, {"seeds", o.seeds}, {"median_evaluations", median(evals)},
                     {"median_us_per_generation", median(usPerGen)}, {"runs", runs}});
}

struct OverheadOptions {
  double eigenGap = OptimizerOptions{}.eigenGapMultiplier;
  std::vector<int> dims{16, 48, 200, 1000};
  int repeats = 5;
  bool pycma = false;
  std::string json;
};

int generationsFor(int n) { return n <= 48 ? 400 : n <= 200 ? 60 : 24; }

double timePerGeneration(OptimizerKind kind, int n, int generations, int repeats, double eigenGap) {
  std::vector<double> times;
  for (int r = 0; r < repeats; ++r) {
    OptimizerOptions o;
    o.seed = r + 1;
    o.tolFun = o.tolX = 0;
    o.eigenGapMultiplier = eigenGap;
    auto opt = makeOptimizer(kind, n, o);
    opt->reset(Eigen::VectorXd::Ones(n), 0.5);
    Eigen::VectorXd fit(opt->populationSize());
    double spent = 0;
    for (int g = 0; g < generations; ++g) {
      auto t0 = Clock::now();
      const Eigen::MatrixXd& pop = opt->ask();
      spent += secondsSince(t0);
      for (int k = 0; k < fit.size(); ++k) fit[k] = pop.col(k).squaredNorm();
      t0 = Clock::now();
      opt->tell(fit);
      spent += secondsSince(t0);
    }
    times.push_back(spent / generations);
  }
  return median(times);
}

std::map<int, double> runPycma(const std::vector<int>& dims, int repeats) {
  std::ostringstream cmd;
  cmd << "python3 " << SPARRING_SOURCE_DIR << "/scripts/pycma_overhead.py";
  for (int n : dims) cmd << " " << n << ":" << generationsFor(n) / (n >= 1000 ? 2 : 1) << ":" << repeats;
  cmd << " 2>/dev/null";
  std::map<int, double> out;
  FILE* p = popen(cmd.str().c_str(), "r");
  if (!p) return out;
  char line[512];
  while (std::fgets(line, sizeof line, p)) {
    try {
      auto j = nlohmann::json::parse(line);
      out[j.at("n").get<int>()] = j.at("us_per_generation").get<double>();
    } catch (const std::exception&) {
    }
  }
  pclose(p);
  return out;
}

void runOverhead(const OverheadOptions& o) {
  std::printf("time per generation excluding the objective (sphere, medians of %d runs)\n", o.repeats);
  std::map<int, double> pycma;
  if (o.pycma) {
    pycma = runPycma(o.dims, o.repeats);
    if (pycma.empty()) std::printf("(pycma baseline unavailable: pip install cma)\n");
  }
  std::printf("%6s %8s %14s %14s %14s %12s\n", "n", "lambda", "cmaes us/gen", "lmmaes us/gen", "pycma us/gen",
              "pycma/cmaes");
  nlohmann::json rows = nlohmann::json::array();
  for (int n : o.dims) {
    const int gens = generationsFor(n);
    const double cma = timePerGeneration(OptimizerKind::CmaEs, n, gens, o.repeats, o.eigenGap) * 1e6;
    const double lm = timePerGeneration(OptimizerKind::LmMaEs, n, gens, o.repeats, 1.0) * 1e6;
    const bool havePy = pycma.count(n);
    std::printf("%6d %8d %14.2f %14.2f ", n, defaultPopulationSize(n), cma, lm);
    if (havePy) std::printf("%14.1f %12.1f\n", pycma[n], pycma[n] / cma);
    else std::printf("%14s %12s\n", "-", "-");
    std::fflush(stdout);
    nlohmann::json row = {{"n", n}, {"lambda", defaultPopulationSize(n)}, {"cmaes_us", cma}, {"lmmaes_us", lm}};
    if (havePy) row["pycma_us"] = pycma[n];
    rows.push_back(row);
  }
  writeJson(o.json, {{"rows", rows}});
}

}  // namespace

void addOptimizeCommand(CLI::App& app) {
  auto o = std::make_shared<OptimizeOptions>();
  auto* cmd = app.add_subcommand("optimize", "Run an optimizer on a test function: evaluations to target");
  cmd->add_option("--function", o->function, "Test function")
      ->capture_default_str()
      ->check(CLI::IsMember(testFunctionNames()));
  cmd->add_option("--dim", o->dim, "Dimension")->capture_default_str()->check(CLI::Range(2, 100000));
  cmd->add_option("--optimizer", o->optimizer, "Optimizer")
      ->capture_default_str()
      ->check(CLI::IsMember({"cmaes", "sepcmaes", "lmmaes", "sampling"}));
  cli::addSeed(*cmd, o->seed, "First seed");
  cmd->add_option("--seeds", o->seeds, "Number of seeds (runs)")->capture_default_str()->check(CLI::Range(1, 1000));
  cmd->add_option("--target", o->target, "Target fitness")->capture_default_str();
  cmd->add_option("--sigma", o->sigma, "Initial step size")->capture_default_str()->check(CLI::PositiveNumber);
  cmd->add_option("--population", o->population, "Population (0: default)")->check(CLI::Range(0, 100000));
  cmd->add_option("--restarts", o->restarts, "IPOP restarts (default: 9 on rastrigin, else 0)");
  cmd->add_option("--max-evals", o->maxEvals, "Evaluation budget (default: 2000 n^2 + 200000)");
  cmd->add_flag("--active", o->active, "Active CMA (negative weights)");
  cmd->add_option("--eigen-gap", o->eigenGap, "CMA-ES decomposition gap, times the tutorial's")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 1000.0));
  cmd->add_option("--json", o->json, "Also write the results to this JSON file");
  cmd->callback([o] { runOptimize(*o); });
}

void addOverheadCommand(CLI::App& app) {
  auto o = std::make_shared<OverheadOptions>();
  auto* cmd = app.add_subcommand("overhead", "Optimizer time per generation excluding the objective");
  cmd->add_option("--dims", o->dims, "Dimensions")->capture_default_str();
  cmd->add_option("--repeats", o->repeats, "Runs per figure (median)")->capture_default_str()->check(CLI::Range(1, 100));
  cmd->add_option("--eigen-gap", o->eigenGap, "CMA-ES decomposition gap, times the tutorial's")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 1000.0));
  cmd->add_flag("--pycma", o->pycma, "Measure pycma (PyPI package cma) in the same run as the baseline");
  cmd->add_option("--json", o->json, "Also write the figures to this JSON file");
  cmd->callback([o] { runOverhead(*o); });
}

}  // namespace sparring::bench
