// The optimizers against the reference behaviour of CMA-ES implementations
// (Hansen's tutorial; pycma/libcmaes figures).
#include <catch2/catch.hpp>
#include <algorithm>
#include <vector>

#include "controllers/cmaes.h"
#include "controllers/minimize.h"
#include "controllers/sep_cmaes.h"
#include "controllers/test_functions.h"

using namespace sparring;

namespace {

MinimizeResult run(TestFunction fn, int n, uint64_t seed, OptimizerKind kind = OptimizerKind::CmaEs,
                   long maxEvals = 1000000) {
  MinimizeOptions s;
  s.kind = kind;
  s.options.seed = seed;
  s.options.targetFitness = 1e-8;
  s.options.maxEvaluations = maxEvals;
  s.x0 = fn == TestFunction::Rosenbrock ? Eigen::VectorXd::Zero(n) : Eigen::VectorXd::Ones(n);
  s.sigma0 = 0.5;
  if (fn == TestFunction::Rastrigin) {
    s.restarts = 9;
    s.restartLow = -1;
    s.restartHigh = 1;
  }
  return minimize([fn](const Eigen::Ref<const Eigen::VectorXd>& x) { return evaluate(fn, x); }, s);
}

// Every seed reaches 1e-8; the median evaluation count stays within the budget.
void expectSolvedWithin(TestFunction fn, int n, long medianBudget, int seeds = 5,
                        OptimizerKind kind = OptimizerKind::CmaEs) {
  std::vector<long> evals;
  for (int seed = 1; seed <= seeds; ++seed) {
    auto r = run(fn, n, seed, kind);
    INFO(testFunctionName(fn) << " n=" << n << " seed " << seed << ": f=" << r.bestFitness << " after "
                              << r.evaluations);
    CHECK(r.bestFitness < 1e-8);
    evals.push_back(r.evaluations);
  }
  std::sort(evals.begin(), evals.end());
  INFO(testFunctionName(fn) << " n=" << n << " median evaluations " << evals[evals.size() / 2]);
  CHECK(evals[evals.size() / 2] <= medianBudget);
}

}  // namespace

TEST_CASE("CMA-ES uses the tutorial's default strategy parameters", "[optimizer]") {
  OptimizerOptions o;
  CmaEs es(10, o);
  CHECK(es.populationSize() == 10);  // 4 + floor(3 ln 10)
  CHECK(es.muEff() == Approx(3.1672).epsilon(1e-3));
  CmaEs es48(48, o);
  CHECK(es48.populationSize() == 15);
}

// Reference medians (methods.md): sphere n=10 ~1250, n=20 ~2400; Rosenbrock n=10 ~5200,
// n=20 ~16000. Budgets leave ~25 % for seed scatter over 5 runs.
TEST_CASE("CMA-ES solves sphere like the reference implementations", "[optimizer][cmaes]") {
  expectSolvedWithin(TestFunction::Sphere, 10, 1600);
  expectSolvedWithin(TestFunction::Sphere, 20, 3000);
  expectSolvedWithin(TestFunction::Sphere, 48, 7000, 3);
}

TEST_CASE("CMA-ES solves Rosenbrock like the reference implementations", "[optimizer][cmaes]") {
  expectSolvedWithin(TestFunction::Rosenbrock, 10, 7500);
  expectSolvedWithin(TestFunction::Rosenbrock, 20, 24000, 3);
}

TEST_CASE("CMA-ES learns the ill-conditioned ellipsoid, cigar and tablet", "[optimizer][cmaes]") {
  expectSolvedWithin(TestFunction::Ellipsoid, 10, 7500);
  expectSolvedWithin(TestFunction::Cigar, 10, 5000, 3);
  expectSolvedWithin(TestFunction::Tablet, 10, 9000, 3);
}

TEST_CASE("IPOP-CMA-ES solves Rastrigin by restarting with larger populations", "[optimizer][cmaes]") {
  auto r = run(TestFunction::Rastrigin, 10, 1);
  CHECK(r.bestFitness < 1e-8);
  CHECK(r.runs > 1);  // the default population gets stuck in a local optimum
  CHECK(r.finalPopulation > 10);
  CHECK(r.evaluations < 1000000);
}

TEST_CASE("active CMA-ES is at least as fast on the ellipsoid", "[optimizer][cmaes]") {
  MinimizeOptions s;
  s.options.targetFitness = 1e-8;
  s.x0 = Eigen::VectorXd::Ones(10);
  auto f = [](const Eigen::Ref<const Eigen::VectorXd>& x) { return evaluate(TestFunction::Ellipsoid, x); };
  long plain = 0, active = 0;
  for (int seed = 1; seed <= 3; ++seed) {
    s.options.seed = seed;
    s.options.activeCovariance = false;
    auto a = minimize(f, s);
    s.options.activeCovariance = true;
    auto b = minimize(f, s);
    CHECK(b.bestFitness < 1e-8);
    plain += a.evaluations;
    active += b.evaluations;
  }
  CHECK(active < plain);
}

// Ros & Hansen (2008): the diagonal's rates are the full ones times (n + 2) / 3; on the
// separable ellipsoid sep-CMA-ES needs far fewer evaluations than CMA-ES from n ~ 10 on
// (it learns n variances, not n^2 / 2 covariances), on sphere about as many; on a
// non-separable problem (Rosenbrock's valley) it is slower than full CMA-ES.
TEST_CASE("sep-CMA-ES learns separable scalings faster than CMA-ES and correlations slower", "[optimizer][sepcmaes]") {
  OptimizerOptions o;
  CmaEs full(20, o);
  SepCmaEs sep(20, o);
  CHECK(sep.populationSize() == full.populationSize());
  CHECK(sep.c1() == Approx(22.0 / 3 * 2 / (21.3 * 21.3 + full.muEff())));
  auto median = [](TestFunction fn, int n, OptimizerKind kind) {
    std::vector<long> evals;
    for (int seed = 1; seed <= 3; ++seed) {
      const auto r = run(fn, n, seed, kind);
      INFO(testFunctionName(fn) << " n=" << n << " " << optimizerName(kind) << " seed " << seed << ": f=" << r.bestFitness);
      CHECK(r.bestFitness < 1e-8);
      evals.push_back(r.evaluations);
    }
    std::sort(evals.begin(), evals.end());
    return evals[1];
  };
  const long sepEllipsoid = median(TestFunction::Ellipsoid, 20, OptimizerKind::SepCmaEs);
  const long fullEllipsoid = median(TestFunction::Ellipsoid, 20, OptimizerKind::CmaEs);
  INFO("ellipsoid n=20 median evaluations: sep " << sepEllipsoid << ", full " << fullEllipsoid);
  CHECK(sepEllipsoid * 3 < fullEllipsoid);
  const long sepSphere = median(TestFunction::Sphere, 20, OptimizerKind::SepCmaEs);
  INFO("sphere n=20: sep " << sepSphere);
  CHECK(sepSphere < 3000);  // CMA-ES's budget above
  const auto sepRosen = run(TestFunction::Rosenbrock, 10, 1, OptimizerKind::SepCmaEs);
  const auto fullRosen = run(TestFunction::Rosenbrock, 10, 1, OptimizerKind::CmaEs);
  INFO("Rosenbrock n=10: sep " << sepRosen.evaluations << " (f " << sepRosen.bestFitness << "), full " << fullRosen.evaluations);
  CHECK(sepRosen.evaluations > fullRosen.evaluations);
  // Its covariance is a diagonal that learned the ellipsoid's scaling: variances
  // falling along the axes as the function's weights rise.
  SepCmaEs es(10, o);
  es.reset(Eigen::VectorXd::Ones(10), 0.5);
  for (int g = 0; g < 300 && !es.stopped(); ++g) {
    const Eigen::MatrixXd& pop = es.ask();
    Eigen::VectorXd f(pop.cols());
    for (int k = 0; k < pop.cols(); ++k) f[k] = evaluate(TestFunction::Ellipsoid, pop.col(k));
    es.tell(f);
  }
  CHECK(es.variances()[0] > 100 * es.variances()[9]);
}

TEST_CASE("LM-MA-ES converges on sphere and Rosenbrock", "[optimizer][lmmaes]") {
  expectSolvedWithin(TestFunction::Sphere, 48, 7000, 3, OptimizerKind::LmMaEs);
  auto r = run(TestFunction::Rosenbrock, 10, 1, OptimizerKind::LmMaEs);
  CHECK(r.bestFitness < 1e-8);
}

TEST_CASE("CMA-ES beats predictive sampling at equal budget", "[optimizer][sampling]") {
  auto cma = run(TestFunction::Ellipsoid, 10, 3, OptimizerKind::CmaEs, 3000);
  auto ps = run(TestFunction::Ellipsoid, 10, 3, OptimizerKind::Sampling, 3000);
  CHECK(cma.bestFitness < ps.bestFitness / 100);
}

TEST_CASE("the same seed gives the same candidates and result, another seed does not", "[optimizer]") {
  for (auto kind : {OptimizerKind::CmaEs, OptimizerKind::SepCmaEs, OptimizerKind::LmMaEs, OptimizerKind::Sampling}) {
    OptimizerOptions o;
    o.seed = 42;
    auto a = makeOptimizer(kind, 12, o), b = makeOptimizer(kind, 12, o);
    o.seed = 43;
    auto c = makeOptimizer(kind, 12, o);
    for (auto* opt : {a.get(), b.get(), c.get()}) opt->reset(Eigen::VectorXd::Ones(12), 0.3);
    Eigen::VectorXd fit(a->populationSize());
    bool differs = false;
    for (int g = 0; g < 30; ++g) {
      const Eigen::MatrixXd pa = a->ask(), pb = b->ask(), pc = c->ask();
      REQUIRE((pa.array() == pb.array()).all());
      differs = differs || !(pa.array() == pc.array()).all();
      for (int k = 0; k < fit.size(); ++k) fit[k] = evaluate(TestFunction::Rosenbrock, pa.col(k));
      a->tell(fit);
      b->tell(fit);
      for (int k = 0; k < fit.size(); ++k) fit[k] = evaluate(TestFunction::Rosenbrock, pc.col(k));
      c->tell(fit);
    }
    CHECK(differs);
    CHECK(a->bestFitness() == b->bestFitness());
    CHECK((a->best().array() == b->best().array()).all());
  }
}

TEST_CASE("an injected optimum is adopted", "[optimizer]") {
  for (auto kind : {OptimizerKind::CmaEs, OptimizerKind::SepCmaEs, OptimizerKind::LmMaEs, OptimizerKind::Sampling}) {
    OptimizerOptions o;
    auto opt = makeOptimizer(kind, 8, o);
    const Eigen::VectorXd optimum = Eigen::VectorXd::Constant(8, 3.0);  // far outside the sampling cloud
    opt->reset(Eigen::VectorXd::Zero(8), 0.1);
    Eigen::VectorXd fit(opt->populationSize());
    auto f = [&](const Eigen::VectorXd& x) { return (x - optimum).squaredNorm(); };
    for (int g = 0; g < 40; ++g) {
      const Eigen::MatrixXd& pop = opt->ask();
      if (g == 0) opt->inject(1, optimum);
      for (int k = 0; k < fit.size(); ++k) fit[k] = f(pop.col(k));
      opt->tell(fit);
    }
    INFO(optimizerName(kind));
    CHECK(opt->bestFitness() == 0.0);
    CHECK((opt->best().array() == optimum.array()).all());
    // The mean moved toward it (clipped steps still pull the distribution over).
    CHECK((opt->mean() - optimum).norm() < 0.5 * optimum.norm());
  }
}

TEST_CASE("bounded runs never return or evaluate infeasible points", "[optimizer]") {
  for (auto kind : {OptimizerKind::CmaEs, OptimizerKind::SepCmaEs, OptimizerKind::LmMaEs, OptimizerKind::Sampling}) {
    OptimizerOptions o;
    o.lower = Eigen::VectorXd::Constant(6, -0.5);
    o.upper = Eigen::VectorXd::Constant(6, 2.0);
    auto opt = makeOptimizer(kind, 6, o);
    opt->reset(Eigen::VectorXd::Constant(6, 1.5), 1.0);
    Eigen::VectorXd fit(opt->populationSize());
    // Unconstrained optimum at -1: the constrained one is on the lower bound.
    auto f = [](const Eigen::VectorXd& x) { return (x.array() + 1).square().sum(); };
    for (int g = 0; g < 150; ++g) {
      const Eigen::MatrixXd& pop = opt->ask();
      if (g == 3) opt->inject(0, Eigen::VectorXd::Constant(6, -10.0));  // infeasible injection is repaired
      REQUIRE((pop.array() >= -0.5).all());
      REQUIRE((pop.array() <= 2.0).all());
      for (int k = 0; k < fit.size(); ++k) fit[k] = f(pop.col(k));
      opt->tell(fit);
    }
    INFO(optimizerName(kind));
    CHECK((opt->best().array() >= -0.5).all());
    CHECK((opt->best().array() <= 2.0).all());
    CHECK(opt->bestFitness() < 1.5 + 1e-3);  // 6 * 0.25 at the bound
  }
}

TEST_CASE("termination criteria stop the run", "[optimizer]") {
  OptimizerOptions o;
  o.maxIterations = 7;
  auto opt = makeOptimizer(OptimizerKind::CmaEs, 5, o);
  opt->reset(Eigen::VectorXd::Ones(5), 0.5);
  Eigen::VectorXd fit(opt->populationSize());
  while (!opt->stopped()) {
    const auto& pop = opt->ask();
    for (int k = 0; k < fit.size(); ++k) fit[k] = evaluate(TestFunction::Sphere, pop.col(k));
    opt->tell(fit);
  }
  CHECK(opt->stopReason() == StopReason::MaxIterations);
  CHECK(opt->generation() == 7);

  // A flat function stops on tolfun.
  OptimizerOptions flat;
  auto f2 = makeOptimizer(OptimizerKind::CmaEs, 5, flat);
  f2->reset(Eigen::VectorXd::Ones(5), 0.5);
  Eigen::VectorXd constant = Eigen::VectorXd::Constant(f2->populationSize(), 1.0);
  for (int g = 0; g < 1000 && !f2->stopped(); ++g) {
    f2->ask();
    f2->tell(constant);
  }
  CHECK(f2->stopReason() == StopReason::TolFun);
  CHECK_THROWS_AS(f2->tell(constant), std::logic_error);  // tell without ask
}

namespace {
// Runs ask/tell on f until the optimizer stops (at most 20000 generations).
template <class F>
void runToStop(Optimizer& opt, F f) {
  Eigen::VectorXd fit(opt.populationSize());
  for (int g = 0; g < 20000 && !opt.stopped(); ++g) {
    const auto& pop = opt.ask();
    for (int k = 0; k < fit.size(); ++k) fit[k] = f(pop.col(k));
    opt.tell(fit);
  }
}
}  // namespace

TEST_CASE("each stop criterion stops the run for its own reason", "[optimizer]") {
  auto sphere = [](const Eigen::VectorXd& x) { return evaluate(TestFunction::Sphere, x); };
  SECTION("target") {
    OptimizerOptions o;
    o.targetFitness = 1e-6;
    auto opt = makeOptimizer(OptimizerKind::CmaEs, 5, o);
    opt->reset(Eigen::VectorXd::Ones(5), 0.5);
    runToStop(*opt, sphere);
    CHECK(opt->stopReason() == StopReason::Target);
    CHECK(opt->bestFitness() <= 1e-6);
  }
  SECTION("max evaluations") {
    OptimizerOptions o;
    o.maxEvaluations = 50;
    auto opt = makeOptimizer(OptimizerKind::LmMaEs, 5, o);
    opt->reset(Eigen::VectorXd::Ones(5), 0.5);
    runToStop(*opt, sphere);
    CHECK(opt->stopReason() == StopReason::MaxEvaluations);
    CHECK(opt->evaluations() >= 50);
    CHECK(opt->evaluations() < 50 + opt->populationSize());  // the first generation past the limit
  }
  SECTION("tolx") {
    OptimizerOptions o;
    o.tolX = 1e-4;
    o.tolFun = 0;  // off: the step size decides
    auto opt = makeOptimizer(OptimizerKind::CmaEs, 5, o);
    opt->reset(Eigen::VectorXd::Ones(5), 0.5);
    runToStop(*opt, sphere);
    CHECK(opt->stopReason() == StopReason::TolX);
    CHECK(opt->sigma() < 1e-3);
  }
  SECTION("condition") {
    OptimizerOptions o;
    o.maxCondition = 1e3;  // the ellipsoid's Hessian has condition 1e6: C must grow past 1e3
    o.tolFun = 0;
    auto opt = makeOptimizer(OptimizerKind::CmaEs, 5, o);
    opt->reset(Eigen::VectorXd::Ones(5), 0.5);
    runToStop(*opt, [](const Eigen::VectorXd& x) { return evaluate(TestFunction::Ellipsoid, x); });
    CHECK(opt->stopReason() == StopReason::Condition);
  }
}

TEST_CASE("recenter keeps what CMA-ES learned and moves the search", "[optimizer]") {
  OptimizerOptions o;
  auto opt = makeOptimizer(OptimizerKind::CmaEs, 4, o);
  opt->reset(Eigen::VectorXd::Zero(4), 1.0);
  Eigen::VectorXd fit(opt->populationSize());
  for (int g = 0; g < 30; ++g) {  // learn a step size on a sphere around 2
    const auto& pop = opt->ask();
    for (int k = 0; k < fit.size(); ++k) fit[k] = (pop.col(k).array() - 2).square().sum();
    opt->tell(fit);
  }
  const double learned = opt->sigma();
  REQUIRE(learned < 0.5);  // it did adapt
  const Eigen::VectorXd there = Eigen::VectorXd::Constant(4, -3.0);
  opt->recenter(there);
  CHECK(opt->sigma() == learned);
  CHECK((opt->mean().array() == there.array()).all());
  CHECK(std::isinf(opt->bestFitness()));  // the old best belonged to the old place
  CHECK_FALSE(opt->stopped());
  // The next candidates come from around the new mean at the learned scale.
  const auto& pop = opt->ask();
  for (int k = 0; k < pop.cols(); ++k) CHECK((pop.col(k) - there).norm() < 10 * learned * 2);
}

TEST_CASE("misuse of ask, inject and tell is refused with a clear error", "[optimizer]") {
  for (auto kind : {OptimizerKind::CmaEs, OptimizerKind::SepCmaEs, OptimizerKind::LmMaEs, OptimizerKind::Sampling}) {
    INFO(optimizerName(kind));
    auto opt = makeOptimizer(kind, 3, OptimizerOptions{});
    opt->reset(Eigen::VectorXd::Zero(3), 0.5);
    CHECK_THROWS_WITH(opt->inject(0, Eigen::VectorXd::Zero(3)), "inject() before ask()");
    opt->ask();
    CHECK_THROWS_AS(opt->inject(0, Eigen::VectorXd::Zero(4)), std::invalid_argument);  // wrong size
    CHECK_THROWS_AS(opt->inject(opt->populationSize(), Eigen::VectorXd::Zero(3)), std::invalid_argument);
    CHECK_THROWS_WITH(opt->tell(Eigen::VectorXd::Zero(opt->populationSize() + 1)), "tell: one fitness per candidate");
    CHECK(opt->generation() == 0);  // a refused tell changed nothing
    opt->tell(Eigen::VectorXd::Zero(opt->populationSize()));
    CHECK(opt->generation() == 1);
    CHECK_THROWS_AS(opt->recenter(Eigen::VectorXd::Zero(2)), std::invalid_argument);
  }
}
