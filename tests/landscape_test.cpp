// The landscape tool (Publication IV): directions, slices, the Hessian's numbers, the
// pendulum's thesis cost, torque actions and early termination.
#include <catch2/catch.hpp>

#include "controllers/boxer_controller.h"
#include <cmath>
#include <numbers>

#include "controllers/envs/env_registry.h"
#include "controllers/landscape/hessian.h"
#include "controllers/landscape/objective.h"
#include "controllers/landscape/slice.h"
#include "controllers/learning/env.h"
#include "engine/scene_def.h"
#include "game/content.h"
#include "game/scenarios.h"

using namespace sparring;

namespace {

// cost = 1/2 x^T A x + ripple * sum(1 - cos(4 pi x_i)): a known Hessian (A + ripple 16 pi^2 I
// at 0), and with ripple many local minima.
class QuadraticObjective : public Objective {
 public:
  QuadraticObjective(Eigen::MatrixXd a, double ripple) : a_(std::move(a)), ripple_(ripple) {}
  double cost(const Eigen::VectorXd& x) override {
    double r = 0;
    for (int i = 0; i < x.size(); ++i) r += 1 - std::cos(4 * std::numbers::pi * x[i]);
    return 0.5 * x.dot(a_ * x) + ripple_ * r;
  }

 private:
  Eigen::MatrixXd a_;
  double ripple_;
};

LandscapeProblem quadraticProblem(const Eigen::MatrixXd& a, double ripple = 0) {
  LandscapeProblem p;
  p.kind = "test";
  p.dimension = static_cast<int>(a.rows());
  p.center = Eigen::VectorXd::Zero(p.dimension);
  p.scale = 1;
  p.makeObjective = [a, ripple] { return std::make_unique<QuadraticObjective>(a, ripple); };
  return p;
}

EpisodeOptions pendulumSettings(int horizon) {
  EpisodeOptions s;
  s.env = "pendulum";
  s.assets = assetDir();
  s.options.task = "thesis";
  s.horizon = horizon;
  return s;
}

}  // namespace

TEST_CASE("slice directions are orthogonal and scaled and fixed by the seed", "[landscape]") {
  const SliceDirections d = randomDirections(50, 3.0, 7);
  CHECK(d.d1.norm() == Approx(3.0));
  CHECK(d.d2.norm() == Approx(3.0));
  CHECK(std::abs(d.d1.dot(d.d2)) < 1e-12);
  const SliceDirections again = randomDirections(50, 3.0, 7), other = randomDirections(50, 3.0, 8);
  CHECK(again.d1 == d.d1);
  CHECK(again.d2 == d.d2);
  CHECK(other.d1 != d.d1);
  CHECK_THROWS_AS(randomDirections(1, 1.0, 1), std::invalid_argument);
}

TEST_CASE("the Hessian analysis gives kappa and the diagonal share and the spread", "[landscape]") {
  HessianReport r;
  r.matrix = Eigen::Vector2d(1, 4).asDiagonal();
  analyseHessian(r);
  CHECK(r.conditionNumber == Approx(4));
  CHECK(r.diagonalShare == Approx(1));
  CHECK(r.negativeEigenvalues == 0);
  r.matrix.resize(2, 2);
  r.matrix << 2, 1, 1, 2;  // eigenvalues 1 and 3; diagonal mass 8 of 10
  analyseHessian(r);
  CHECK(r.eigenvalues[0] == Approx(1));
  CHECK(r.eigenvalues[1] == Approx(3));
  CHECK(r.conditionNumber == Approx(3));
  CHECK(r.diagonalShare == Approx(0.8));
  r.matrix << 1, 0, 0, -2;
  analyseHessian(r);
  CHECK(r.negativeEigenvalues == 1);
  CHECK(r.conditionNumber == Approx(2));
}

TEST_CASE("finite differences recover a known Hessian the same at any thread count", "[landscape]") {
  Eigen::MatrixXd a(3, 3);
  a << 4, 1, 0, 1, 3, -1, 0, -1, 2;
  const LandscapeProblem p = quadraticProblem(a);
  HessianOptions s;
  s.step = 1e-3 * std::sqrt(3.0);  // h = 1e-3
  RolloutPool one(1), two(2);
  const HessianReport r1 = finiteDifferenceHessian(p, p.center, s, one);
  const HessianReport r2 = finiteDifferenceHessian(p, p.center, s, two);
  CHECK((r1.matrix - a).cwiseAbs().maxCoeff() < 1e-6);
  CHECK(r1.matrix == r2.matrix);
  CHECK(r1.evaluations == 2 * 3 * 3 + 1);
  s.coordinates = 2;  // a principal submatrix over 2 of the 3
  const HessianReport sub = finiteDifferenceHessian(p, p.center, s, two);
  REQUIRE(sub.coordinates.size() == 2);
  CHECK(sub.matrix(0, 1) == Approx(a(sub.coordinates[0], sub.coordinates[1])).margin(1e-6));
  s.maxEvaluations = 10;
  s.coordinates = 0;
  CHECK_THROWS_WITH(finiteDifferenceHessian(p, p.center, s, one), Catch::Contains("--hessian-coords"));
}

TEST_CASE("a slice finds one minimum in a bowl and many in a rippled one at any thread count", "[landscape]") {
  const Eigen::MatrixXd a = Eigen::MatrixXd::Identity(4, 4);
  const SliceDirections d = randomDirections(4, 1.0, 3);
  RolloutPool one(1), two(2);
  const Grid bowl = evaluateSlice(quadraticProblem(a), d, 21, 1.0, two);
  CHECK(countLocalMinima(bowl.cost) == 1);
  Eigen::Index i, j;
  bowl.cost.minCoeff(&i, &j);
  CHECK(i == 10);
  CHECK(j == 10);
  const Grid rippled1 = evaluateSlice(quadraticProblem(a, 0.5), d, 41, 1.0, one);
  const Grid rippled2 = evaluateSlice(quadraticProblem(a, 0.5), d, 41, 1.0, two);
  CHECK(countLocalMinima(rippled1.cost) > 4);
  CHECK(rippled1.cost == rippled2.cost);
  CHECK(countLocalMinima(std::vector<double>{0, 1, 2, 1, 3}) == 1);  // the end points never count
}

TEST_CASE("the thesis pendulum cost is angle squared plus torque squared before the step", "[landscape]") {
  EnvOptions o;
  o.task = "thesis";
  auto env = makeEnv("pendulum", assetDir(), o);
  Eigen::VectorXd obs(3), action(1);
  env->reset(5, obs);
  const double angle = std::atan2(obs[1], obs[0]);
  action[0] = 1.5;
  CHECK(env->step(action, obs).reward == Approx(-(angle * angle + 1.5 * 1.5)));
  o.task = "swing";
  CHECK_THROWS_WITH(makeEnv("pendulum", assetDir(), o), Catch::Contains("known: default, thesis"));
  o.task = "thesis";  // pendulum's alone: the locomotion envs' tasks are the LLC paper's
  CHECK_THROWS_WITH(makeEnv("hopper", assetDir(), o), Catch::Contains("unknown task 'thesis' (known: default, walk, run"));
}

TEST_CASE("pendulum trajectory optimization gets less separable and worse conditioned with the horizon", "[landscape]") {
  // Publication IV's first finding on the cheapest case (tens of milliseconds).
  RolloutPool pool(2);
  HessianOptions s;
  const LandscapeProblem shortHorizon = trajectoryProblem(pendulumSettings(10));
  const LandscapeProblem longHorizon = trajectoryProblem(pendulumSettings(40));
  CHECK(shortHorizon.dimension == 10);
  const HessianReport h10 = finiteDifferenceHessian(shortHorizon, shortHorizon.center, s, pool);
  const HessianReport h40 = finiteDifferenceHessian(longHorizon, longHorizon.center, s, pool);
  CHECK(h10.diagonalShare > 0.95);
  CHECK(h40.diagonalShare < 0.5);
  CHECK(h40.conditionNumber > 5 * h10.conditionNumber);
}

TEST_CASE("the pendulum gain sweep is deterministic and more multimodal with a longer episode", "[landscape]") {
  RolloutPool one(1), two(2);
  EpisodeOptions s = pendulumSettings(50);
  s.episodes = 20;
  const LandscapeProblem shortEpisodes = pendulumGainProblem(s);
  const std::vector<double> a = evaluateLine(shortEpisodes, -1, 1, 101, one), b = evaluateLine(shortEpisodes, -1, 1, 101, two);
  CHECK(a == b);
  s.horizon = 400;
  const std::vector<double> c = evaluateLine(pendulumGainProblem(s), -1, 1, 101, two);
  CHECK(countLocalMinima(c) > countLocalMinima(a));
  s.env = "hopper";
  CHECK_THROWS_AS(pendulumGainProblem(s), std::invalid_argument);
}

TEST_CASE("torque actions drive the joints directly and target actions stay the default", "[landscape][engine]") {
  EnvOptions o;
  o.actions = "torque";
  auto env = makeEnv("hopper", assetDir(), o);
  const int n = env->spec().actions;
  Eigen::VectorXd obs(env->spec().observations), action = Eigen::VectorXd::Zero(n);
  const std::vector<std::string> names = env->stateNames();
  const size_t firstJoint = 4;  // root_x, root_y, root_z, pitch, then the DOFs
  REQUIRE(names.size() == firstJoint + n);
  auto angleAfter = [&](double a) {
    env->reset(1, obs);
    action.setZero();
    action[n - 1] = a;  // the foot
    for (int t = 0; t < 5; ++t) env->step(action, obs);
    return env->state()[firstJoint + n - 1];
  };
  const double up = angleAfter(1), down = angleAfter(-1), none = angleAfter(0);
  CHECK(up > none + 0.01);
  CHECK(down < none - 0.01);
  o.actions = "force";
  CHECK_THROWS_WITH(makeEnv("hopper", assetDir(), o), Catch::Contains("known: target, torque"));
  o.actions = "torque";
  CHECK_THROWS_AS(makeEnv("quadratic2d", assetDir(), o), std::invalid_argument);
}

TEST_CASE("without early termination a falling hopper's actions play on", "[landscape]") {
  EpisodeOptions s;
  s.env = "hopper";
  s.assets = assetDir();
  s.horizon = 150;
  const LandscapeProblem on = trajectoryProblem(s);
  s.earlyTermination = false;
  const LandscapeProblem off = trajectoryProblem(s);
  // Full extension of every joint throws the hopper over well within the horizon.
  const Eigen::VectorXd x = Eigen::VectorXd::Constant(on.dimension, 1.0);
  const double withTermination = on.makeObjective()->cost(x), without = off.makeObjective()->cost(x);
  CHECK(withTermination != without);
  CHECK(on.makeObjective()->cost(x) == withTermination);  // pure: the same bits again
}

TEST_CASE("the boxer reach landscape is the MPC's spline cost around holding still", "[landscape]") {
  ScenarioOptions c = scenarioConfig(loadContent({}, assetDir()));
  c.threads = 1;
  const LandscapeProblem p = reachLandscape(c);
  const int dofs = static_cast<int>(scenarioConfig(loadContent({}, assetDir())).scene.characters[0].def.dofCount());
  CHECK(p.dimension == 3 * dofs);  // three knots per DOF, as the MPC plans
  auto objective = p.makeObjective();
  const double still = objective->cost(p.center);
  CHECK(std::isfinite(still));
  CHECK(objective->cost(p.center) == still);
  const SliceDirections d = randomDirections(p.dimension, p.scale, 2);
  CHECK(objective->cost(p.center + 0.5 * d.d1) != still);
  // The MPC itself, planning one tick from the same start with the same command: the
  // landscape prices its chosen plan exactly as the MPC did, and that plan lies below
  // holding still (the valley the MPC found is in the landscape).
  const ReachOptions r = reachSetup(c);
  BoxerController mpc(c.scene, 0, r.settings, 1);
  mpc.setCommand(r.command);
  mpc.tick(r.start, OpponentModel{});
  REQUIRE(mpc.plan().knots.size() == p.center.size());
  CHECK(objective->cost(mpc.plan().knots) == mpc.stats().bestCost);
  CHECK(mpc.stats().bestCost < still);
}
