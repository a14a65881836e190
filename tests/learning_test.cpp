// The learning core: gradients against finite differences, save/load, envs, GAE,
// PPO-CMA's variance adaptation on the didactic quadratic, and training smoke runs.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <random>
#include <csignal>
#include <nlohmann/json.hpp>
#include <sys/wait.h>
#include <unistd.h>

#include "controllers/envs/env_registry.h"
#include "controllers/learning/gae.h"
#include "controllers/learning/locomotion_env.h"
#include "controllers/learning/losses.h"
#include "controllers/learning/pendulum_env.h"
#include "controllers/learning/policy_file.h"
#include "controllers/learning/quadratic_env.h"
#include "controllers/learning/trainer.h"
#include "engine/asset_error.h"
#include "engine/scene_def.h"
#include "test_files.h"

using namespace sparring;

namespace {

Eigen::MatrixXd randomMatrix(int rows, int cols, std::mt19937_64& rng, double scale = 1) {
  std::normal_distribution<double> n(0, scale);
  Eigen::MatrixXd m(rows, cols);
  for (int j = 0; j < cols; ++j)
    for (int i = 0; i < rows; ++i) m(i, j) = n(rng);
  return m;
}

// Largest relative difference between an analytic gradient and central differences of loss().
template <class Loss>
double gradientError(Eigen::VectorXd& params, const Eigen::VectorXd& analytic, Loss loss) {
  double worst = 0;
  for (long i = 0; i < params.size(); ++i) {
    const double keep = params[i], h = 1e-6;
    params[i] = keep + h;
    const double up = loss();
    params[i] = keep - h;
    const double down = loss();
    params[i] = keep;
    const double numeric = (up - down) / (2 * h);
    worst = std::max(worst, std::abs(numeric - analytic[i]) / std::max(1e-3, std::abs(numeric) + std::abs(analytic[i])));
  }
  return worst;
}

// In a folder of this test process's own, so that two checkouts testing at once never collide.
std::string tempFile(const std::string& name) {
  static const test::TempDir dir;
  return dir.file(name);
}

}  // namespace

TEST_CASE("MLP gradients match finite differences for every activation", "[learning]") {
  for (Activation a : {Activation::Linear, Activation::Tanh, Activation::Relu, Activation::LeakyRelu, Activation::Swish}) {
    INFO(activationName(a));
    std::mt19937_64 rng(3);
    Mlp net({4, 7, 5, 3}, a, a == Activation::Linear ? Activation::Tanh : Activation::Linear);
    net.initOrthogonal(rng, 1.3, 0.7);
    net.parameters() += 0.1 * randomMatrix(net.parameterCount(), 1, rng);  // non-zero biases
    const Eigen::MatrixXd x = randomMatrix(4, 6, rng), w = randomMatrix(3, 6, rng);
    auto loss = [&] { return (net.forward(x).array() * w.array()).sum(); };
    loss();
    Eigen::VectorXd grad = Eigen::VectorXd::Zero(net.parameterCount());
    Eigen::MatrixXd dInput;
    net.backward(w, grad, &dInput);
    CHECK(gradientError(net.parameters(), grad, loss) < 1e-5);
    // The input gradient too (what a policy inside a differentiable pipeline needs).
    Eigen::MatrixXd xp = x;
    double worst = 0;
    for (int i = 0; i < x.size(); ++i) {
      xp = x;
      xp.data()[i] += 1e-6;
      const double up = (net.forward(xp).array() * w.array()).sum();
      xp.data()[i] -= 2e-6;
      const double down = (net.forward(xp).array() * w.array()).sum();
      worst = std::max(worst, std::abs((up - down) / 2e-6 - dInput.data()[i]));
    }
    CHECK(worst < 1e-5);
  }
}

TEST_CASE("infer() gives forward()'s output for one state", "[learning]") {
  std::mt19937_64 rng(5);
  Mlp net({3, 16, 16, 2}, Activation::Swish);
  net.initOrthogonal(rng, 1, 1);
  const Eigen::MatrixXd x = randomMatrix(3, 1, rng);
  Eigen::VectorXd y(2);
  net.infer(x.col(0), y);
  CHECK((net.forward(x).col(0) - y).norm() < 1e-14);
}

TEST_CASE("policy losses: gradients through the Gaussian policy match finite differences", "[learning]") {
  for (int variant = 0; variant < 3; ++variant) {
    PolicyOptions c;
    c.hidden = {6};
    c.activation = Activation::Tanh;
    c.std = variant == 0 ? StdMode::Free : StdMode::Network;
    c.softClip = variant == 2;
    INFO("variant " << variant);
    std::mt19937_64 rng(11);
    GaussianPolicy p(3, Eigen::Vector2d(-1, -2), Eigen::Vector2d(1, 2), c, rng);
    p.meanParameters() += 0.3 * randomMatrix(p.meanParameters().size(), 1, rng);
    p.stdParameters() += 0.3 * randomMatrix(p.stdParameters().size(), 1, rng);
    const Eigen::MatrixXd x = randomMatrix(3, 8, rng), a = randomMatrix(2, 8, rng, 0.8);
    const Eigen::RowVectorXd adv = randomMatrix(1, 8, rng), w = randomMatrix(1, 8, rng).cwiseAbs();
    Eigen::MatrixXd mean, logStd;
    p.forward(x, mean, logStd);
    // Old log-probabilities near the current ones, so some ratios clip and some do not.
    const Eigen::RowVectorXd oldLogp = GaussianLogProb::value(a, mean, logStd) + 0.15 * randomMatrix(1, 8, rng);
    for (int lossKind = 0; lossKind < 2; ++lossKind) {
      INFO((lossKind == 0 ? "clipped surrogate" : "weighted likelihood"));
      auto loss = [&] {
        Eigen::MatrixXd m, s;
        p.forward(x, m, s);
        Eigen::RowVectorXd d;
        const Eigen::RowVectorXd lp = GaussianLogProb::value(a, m, s);
        return lossKind == 0 ? clippedSurrogateLoss(lp, oldLogp, adv, 0.1, d) : weightedLikelihoodLoss(lp, w, d);
      };
      p.forward(x, mean, logStd);
      Eigen::RowVectorXd dLogp;
      const Eigen::RowVectorXd lp = GaussianLogProb::value(a, mean, logStd);
      if (lossKind == 0) clippedSurrogateLoss(lp, oldLogp, adv, 0.1, dLogp);
      else weightedLikelihoodLoss(lp, w, dLogp);
      Eigen::MatrixXd dMean, dStd;
      GaussianLogProb::gradients(a, mean, logStd, dMean, dStd);
      Eigen::VectorXd gMean = Eigen::VectorXd::Zero(p.meanParameters().size()), gStd = Eigen::VectorXd::Zero(p.stdParameters().size());
      p.backwardMean(dMean.array().rowwise() * dLogp.array(), gMean);
      p.backwardStd(dStd.array().rowwise() * dLogp.array(), gStd);
      CHECK(gradientError(p.meanParameters(), gMean, loss) < 1e-5);
      CHECK(gradientError(p.stdParameters(), gStd, loss) < 1e-5);
    }
  }
}

TEST_CASE("the squared-error value loss has the right gradient", "[learning]") {
  Eigen::RowVectorXd v(3), t(3), d;
  v << 1, 2, 3;
  t << 0, 2, 5;
  CHECK(squaredErrorLoss(v, t, d) == Approx((1 + 0 + 4) / 6.0));
  CHECK(d[0] == Approx(1 / 3.0));
  CHECK(d[2] == Approx(-2 / 3.0));
}

TEST_CASE("the absolute-error value loss has a gradient of constant size", "[learning]") {
  Eigen::RowVectorXd v(3), t(3), d;
  v << 1, 2, 300;
  t << 0, 2, 5;
  CHECK(absoluteErrorLoss(v, t, d) == Approx((1 + 0 + 295) / 3.0));
  CHECK(d[0] == Approx(1 / 3.0));
  CHECK(d[1] == 0);                 // at the kink
  CHECK(d[2] == Approx(1 / 3.0));   // a large error pulls no harder than a small one
  v[2] = -300;
  absoluteErrorLoss(v, t, d);
  CHECK(d[2] == Approx(-1 / 3.0));
}

TEST_CASE("a clipped ratio stops the PPO gradient", "[learning]") {
  Eigen::RowVectorXd logp(2), old(2), adv(2), d;
  logp << std::log(1.5), std::log(1.05);
  old << 0, 0;
  adv << 1, 1;
  clippedSurrogateLoss(logp, old, adv, 0.2, d);
  CHECK(d[0] == 0);                       // ratio 1.5 > 1.2 with A > 0: clipped
  CHECK(d[1] == Approx(-1.05 / 2));       // inside the trust region
}

TEST_CASE("Adam minimizes a quadratic, and gradient clipping bounds the joint norm", "[learning]") {
  Eigen::VectorXd x = Eigen::VectorXd::Constant(3, 5), g;
  Adam adam(3, {0.1});
  for (int i = 0; i < 500; ++i) {
    g = 2 * x;
    adam.step(x, g);
  }
  CHECK(x.norm() < 1e-2);
  Eigen::VectorXd a = Eigen::VectorXd::Constant(4, 3), b = Eigen::VectorXd::Constant(4, 4);
  CHECK(clipGradientNorm({&a, &b}, 1.0) == Approx(10));
  CHECK(std::sqrt(a.squaredNorm() + b.squaredNorm()) == Approx(1.0).epsilon(1e-5));
}

TEST_CASE("a policy file round-trips bit for bit and bad files are refused by name", "[learning]") {
  PolicyOptions c;
  c.std = StdMode::Network;
  c.softClip = true;
  c.activation = Activation::LeakyRelu;
  std::mt19937_64 rng(2);
  GaussianPolicy p(3, Eigen::VectorXd::Constant(1, -2), Eigen::VectorXd::Constant(1, 2), c, rng);
  p.meanParameters() = randomMatrix(p.meanParameters().size(), 1, rng);
  RunningNormalizer norm(3);
  norm.update(randomMatrix(3, 50, rng));
  const std::string path = tempFile("policy.json");
  savePolicy(path, "pendulum", p, &norm);
  const PolicyFile back = loadPolicy(path);
  CHECK(back.env == "pendulum");
  CHECK(back.policy.meanParameters() == p.meanParameters());
  CHECK(back.policy.stdParameters() == p.stdParameters());
  CHECK(back.normalizer.mean() == norm.mean());
  CHECK(back.normalizer.variance() == norm.variance());
  Eigen::VectorXd o = Eigen::Vector3d(0.3, -0.2, 1.0), m1(1), s1(1), m2(1), s2(1);
  p.infer(o, m1, s1);
  back.policy.infer(o, m2, s2);
  CHECK(m1 == m2);
  CHECK(s1 == s2);

  std::string text;
  {
    std::ifstream in(path);
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  auto refuses = [&](const std::string& content, const std::string& expected) {
    const std::string bad = tempFile("bad-policy.json");
    std::ofstream(bad) << content;
    try {
      loadPolicy(bad);
      FAIL("loaded a bad policy file");
    } catch (const AssetError& e) {
      CHECK_THAT(e.what(), Catch::Contains(bad) && Catch::Contains(expected));
    }
  };
  refuses(text.substr(0, text.size() / 2), "not valid JSON");
  refuses(R"({"format": "sparring-scene", "version": 1})", "format");
  std::string wrongVersion = text;
  wrongVersion.replace(wrongVersion.find("\"version\":1"), 11, "\"version\":7");
  refuses(wrongVersion, "unsupported version");
  std::string shortParams = text;
  const auto at = shortParams.find("\"parameters\":[") + 14;
  shortParams.erase(at, shortParams.find(',', at) - at + 1);  // one number fewer
  refuses(shortParams, "mean_net.parameters");
  CHECK_THROWS_AS(loadPolicy(tempFile("no-such-policy.json")), AssetError);
}

TEST_CASE("pendulum follows Gymnasium's Pendulum-v1 and is deterministic per seed", "[learning]") {
  PendulumEnv env;
  Eigen::VectorXd o(3), o2(3);
  env.reset(7, o);
  const double th = std::atan2(o[1], o[0]), thdot = o[2];
  CHECK(std::abs(th) <= M_PI);
  CHECK(std::abs(thdot) <= 1);
  const StepResult r = env.step(Eigen::VectorXd::Constant(1, 5.0), o);  // clipped to 2
  const double expectedThdot = thdot + (3 * 10 / 2.0 * std::sin(th) + 3 * 2.0) * 0.05;
  CHECK(o[2] == Approx(expectedThdot));
  CHECK(r.reward == Approx(-(th * th + 0.1 * thdot * thdot + 0.001 * 4)));
  PendulumEnv a, b;
  a.reset(11, o);
  b.reset(11, o2);
  CHECK(o == o2);
  b.reset(12, o2);
  CHECK(o != o2);
  a.reset(11, o);
  int steps = 0;
  for (StepResult s; !s.done(); ++steps) s = a.step(Eigen::VectorXd::Constant(1, 0.5), o);
  CHECK(steps == 200);
}

TEST_CASE("a vector env gives the same steps at 1 and 2 threads", "[learning]") {
  auto run = [](int threads) {
    VectorEnv v([] { return std::make_unique<PendulumEnv>(); }, 4, threads);
    v.reset(3);
    Eigen::MatrixXd acts = Eigen::MatrixXd::Constant(1, 4, 0.7);
    double sum = 0;
    for (int t = 0; t < 450; ++t) {
      v.step(acts);
      for (const auto& r : v.results()) sum += r.reward;
    }
    return std::make_pair(sum, Eigen::MatrixXd(v.observations()));
  };
  const auto one = run(1), two = run(2);
  CHECK(one.first == two.first);
  CHECK(one.second == two.second);
}

TEST_CASE("GAE on a hand-made trajectory", "[learning]") {
  // Two episodes in one env: steps 0-1 end by termination, steps 2-3 are cut by the batch.
  const std::vector<double> r{1, 2, 3, 4}, v{0.5, 1.0, 1.5, 2.0}, next{1.0, 0.0, 2.0, 10.0};
  const std::vector<char> ends{0, 1, 0, 0};
  std::vector<double> adv;
  const double g = 0.9, l = 0.8;
  generalizedAdvantages(r, v, next, ends, g, l, adv);
  const double d1 = 2 + g * 0 - 1.0, d0 = 1 + g * 1.0 - 0.5;
  const double d3 = 4 + g * 10 - 2.0, d2 = 3 + g * 2.0 - 1.5;
  CHECK(adv[1] == Approx(d1));
  CHECK(adv[0] == Approx(d0 + g * l * d1));
  CHECK(adv[3] == Approx(d3));
  CHECK(adv[2] == Approx(d2 + g * l * d3));
  // Lambda 1 gives PPO-CMA's Monte-Carlo critic targets: the discounted rewards to the
  // episode's end, bootstrapped only where the batch cut it.
  generalizedAdvantages(r, v, next, ends, g, 1.0, adv);
  CHECK(adv[0] + v[0] == Approx(1 + g * 2));
  CHECK(adv[1] + v[1] == Approx(2));
  CHECK(adv[2] + v[2] == Approx(3 + g * 4 + g * g * 10));
}

namespace {
// PPO or PPO-CMA-m on the stateless 2D quadratic; the policy std per iteration.
std::vector<double> quadraticStd(Algorithm a, double& finalReturn, long totalSteps = 16000) {
  TrainerOptions c = TrainerOptions::defaults(a);
  c.iterationSteps = 500;
  c.totalSteps = totalSteps;
  c.policy.initStd = 0.05;  // sigma 0.5, about 14 sigma from the optimum
  c.seed = 4;
  if (a != Algorithm::Ppo) {
    // Smaller and faster than the published 2 x 128 at 5e-4, to keep the test short.
    c.policy.hidden = c.valueHidden = {32, 32};
    c.learningRate = 2e-3;
    c.updateSteps = 50;
  }
  Trainer t(c, [] { return std::make_unique<QuadraticEnv>(); });
  std::vector<double> std;
  while (t.steps() < c.totalSteps) {
    const IterationReport r = t.iterate();
    std.push_back(r.policyStd);
    finalReturn = r.meanReturn;
  }
  return std;
}
}  // namespace

TEST_CASE("PPO-CMA widens its variance far from the optimum and narrows it close to it, PPO narrows it early", "[learning][trains]") {
  double cmaReturn = 0, ppoReturn = 0;
  const auto cma = quadraticStd(Algorithm::PpoCmaMirror, cmaReturn);
  const auto ppo = quadraticStd(Algorithm::Ppo, ppoReturn);
  const double start = cma.front();
  CHECK(start == Approx(0.5).epsilon(0.05));
  const double cmaPeak = *std::max_element(cma.begin(), cma.end());
  CHECK(cmaPeak > 2 * start);            // expands while far
  CHECK(cma.back() < 0.5 * cmaPeak);     // and contracts near the optimum
  CHECK(cmaReturn > -5.0);               // near the optimum (the start is -50)
  // PPO never widens: its std only falls, and by the end clearly so.
  INFO("PPO std after 5 iterations " << ppo[5] << ", at the end " << ppo.back());
  CHECK(*std::max_element(ppo.begin() + 1, ppo.end()) < start);
  CHECK(ppo[5] < start);
  CHECK(ppo.back() < 0.8 * start);
}

namespace {
// A small PPO run on pendulum: the returns of its first `iterations` iterations (the
// schedule is always that of 10) and its mean network then.
std::pair<std::vector<double>, Eigen::VectorXd> smallPendulumRun(int iterations) {
  TrainerOptions c = TrainerOptions::defaults(Algorithm::Ppo);
  c.envs = 4;
  c.iterationSteps = 4096;
  c.gamma = 0.9;
  c.learningRate = 1e-3;
  c.totalSteps = 40960;
  c.seed = 1;
  Trainer t(c, [] { return std::make_unique<PendulumEnv>(); });
  std::vector<double> returns;
  for (int i = 0; i < iterations; ++i) returns.push_back(t.iterate().meanReturn);
  return {returns, t.policy().meanParameters()};
}
}  // namespace

// [trains]: a learning outcome, in the release build only (a sanitizer run of the same
// loop finds nothing that the two-iteration test below does not).
TEST_CASE("a small PPO run on pendulum improves its return", "[learning][trains]") {
  const auto [returns, params] = smallPendulumRun(10);
  INFO("first " << returns.front() << " last " << returns.back());
  CHECK(returns.back() > returns.front() + 200);
}

TEST_CASE("PPO training is deterministic: the same seed gives the same networks bit for bit", "[learning]") {
  CHECK(smallPendulumRun(2).second == smallPendulumRun(2).second);
}

TEST_CASE("a checkpoint restores the trainer's networks, moments and counters", "[learning]") {
  TrainerOptions c = TrainerOptions::defaults(Algorithm::PpoCmaMirror);
  c.iterationSteps = 300;
  // Enough critic steps for some advantages to be positive from the first iteration:
  // at 5 every sample was mirrored and the variance network never trained.
  c.updateSteps = 40;
  auto make = [] { return std::make_unique<QuadraticEnv>(); };
  Trainer a(c, make);
  a.iterate();
  a.iterate();
  const std::string path = tempFile("checkpoint.json");
  saveCheckpoint(path, "quadratic2d", a);
  Trainer b(c, make);
  loadCheckpoint(path, "quadratic2d", b);
  CHECK(b.steps() == a.steps());
  CHECK(b.iteration() == a.iteration());
  CHECK(b.policy().meanParameters() == a.policy().meanParameters());
  CHECK(b.policy().stdParameters() == a.policy().stdParameters());
  CHECK(b.value().parameters() == a.value().parameters());
  const std::pair<Adam*, Adam*> adams[] = {{&a.meanAdam(), &b.meanAdam()}, {&a.stdAdam(), &b.stdAdam()},
                                           {&a.valueAdam(), &b.valueAdam()}};
  for (int k = 0; k < 3; ++k) {
    auto [x, y] = adams[k];
    INFO("Adam " << k << " (mean, std, value): " << x->steps() << " steps");
    CHECK(y->firstMoment() == x->firstMoment());
    CHECK(y->secondMoment() == x->secondMoment());
    CHECK(y->steps() == x->steps());
    CHECK(x->steps() > 0);  // each did train
  }
  CHECK(b.observationNormalizer().mean() == a.observationNormalizer().mean());
  CHECK(b.observationNormalizer().variance() == a.observationNormalizer().variance());
  CHECK(b.observationNormalizer().count() == a.observationNormalizer().count());
  CHECK(b.returnNormalizer().variance() == a.returnNormalizer().variance());
  CHECK(b.returnNormalizer().count() == a.returnNormalizer().count());
  // What a resume does: it continues deterministically from the checkpoint (each
  // iteration seeds its own sampling), but with fresh episodes and an empty variance
  // history, so not as the uninterrupted run did.
  Trainer b2(c, make);
  loadCheckpoint(path, "quadratic2d", b2);
  b.iterate();
  b2.iterate();
  a.iterate();
  CHECK(b2.policy().meanParameters() == b.policy().meanParameters());
  CHECK(a.policy().meanParameters() != b.policy().meanParameters());
  CHECK(b.steps() == a.steps());
  CHECK_THROWS_WITH(loadCheckpoint(path, "pendulum", b), Catch::Contains("quadratic2d"));
  TrainerOptions ppo = TrainerOptions::defaults(Algorithm::Ppo);
  Trainer other(ppo, make);
  CHECK_THROWS_WITH(loadCheckpoint(path, "quadratic2d", other), Catch::Contains("ppo-cma-m"));
}

TEST_CASE("the shrinking observation scaler scales by 1 / (2 rms), never grows and acts as a normalizer", "[learning]") {
  ShrinkingScaler s(2);
  Eigen::MatrixXd first(2, 2);
  first << 3, -3,    // rms 3
      0.5, 0.5;      // rms 0.5
  s.update(first);
  CHECK(s.scale()[0] == Approx(1 / (2 * 3.0 + 0.001)));
  CHECK(s.scale()[1] == Approx(1 / (2 * 0.5 + 0.001)));
  // Iterations count alike: the second one's E[x^2] is averaged with the first's.
  Eigen::MatrixXd second(2, 3);
  second << 5, 5, 5,
      0, 0, 0;
  s.update(second);
  CHECK(s.updates() == 2);
  CHECK(s.squareMean()[0] == Approx((9 + 25) / 2.0));
  CHECK(s.scale()[0] == Approx(1 / (2 * std::sqrt(17.0) + 0.001)));
  CHECK(s.scale()[1] == Approx(1 / (2 * 0.5 + 0.001)));  // its rms fell, the scale stays
  Eigen::MatrixXd x(2, 1), y;
  x << 4, -0.25;
  s.normalizer().normalize(x, y);
  CHECK(y(0, 0) == Approx(4 * s.scale()[0]));
  CHECK(y(1, 0) == Approx(-0.25 * s.scale()[1]));
}

TEST_CASE("PPO-CMA with the shrinking scaler trains on scaled states and resumes with its scaler", "[learning]") {
  TrainerOptions c = TrainerOptions::defaults(Algorithm::PpoCmaMirror);
  c.observationScaling = ObservationScaling::Shrinking;
  c.iterationSteps = 400;
  c.updateSteps = 5;
  auto make = [] { return std::make_unique<PendulumEnv>(); };
  Trainer a(c, make);
  a.iterate();
  a.iterate();
  const ShrinkingScaler& scaler = a.observationScaler();
  CHECK(scaler.updates() == 2);
  // Pendulum observes cos, sin (|x| <= 1) and a speed up to 8: scales below 1, speed's smallest.
  CHECK((scaler.scale().array() < 1).all());
  CHECK(scaler.scale()[2] < scaler.scale()[0]);
  CHECK(a.observationNormalizer().mean().isZero());
  const std::string path = tempFile("scaler-checkpoint.json");
  saveCheckpoint(path, "pendulum", a);
  Trainer b(c, make);
  loadCheckpoint(path, "pendulum", b);
  CHECK(b.observationScaler().scale() == scaler.scale());
  CHECK(b.observationScaler().squareMean() == scaler.squareMean());
  CHECK(b.observationScaler().updates() == 2);
  CHECK(b.observationNormalizer().variance() == a.observationNormalizer().variance());
  // A checkpoint of a run with the running normalizer has no scaler to resume from.
  TrainerOptions running = c;
  running.observationScaling = ObservationScaling::Running;
  Trainer r(running, make);
  r.iterate();
  saveCheckpoint(path, "pendulum", r);
  CHECK_THROWS_WITH(loadCheckpoint(path, "pendulum", b), Catch::Contains("observation_scaler"));
}

TEST_CASE("a planar root stays in its plane and turns only about y", "[learning]") {
  const LocomotionSpec spec = loadLocomotionSpec(assetPath("envs/walker2d.json"));
  LocomotionEnv env(spec);
  Eigen::VectorXd o(env.spec().observations);
  env.reset(5, o);
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::VectorXd a(env.spec().actions);
  double worstY = 0, worstTilt = 0;
  for (int t = 0; t < 300; ++t) {
    for (int i = 0; i < a.size(); ++i) a[i] = u(rng);
    if (env.step(a, o).done()) env.reset(t, o);
    const World& w = *env.world();
    for (int b = 0; b < static_cast<int>(w.character(0).bones.size()); ++b) {
      worstY = std::max(worstY, std::abs(w.bonePosition(0, b).y()));
      // Every bone's y axis stays the world's y axis (all joints are hinges about y).
      worstTilt = std::max(worstTilt, 1 - w.boneRotation(0, b).col(1).dot(Eigen::Vector3d::UnitY()));
    }
  }
  CHECK(worstY < 1e-3);
  CHECK(worstTilt < 1e-4);
}

TEST_CASE("locomotion envs: deterministic per seed, falls terminate, bad env files are named", "[learning]") {
  for (const char* name : {"hopper", "walker2d", "halfcheetah", "humanoid"}) {
    INFO(name);
    auto a = makeEnv(name, assetDir()), b = makeEnv(name, assetDir());
    const EnvSpec& s = a->spec();
    Eigen::VectorXd oa(s.observations), ob(s.observations), act(s.actions);
    a->reset(3, oa);
    b->reset(3, ob);
    CHECK(oa == ob);
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<double> u(-1, 1);
    double ra = 0, rb = 0;
    for (int t = 0; t < 200; ++t) {
      for (int i = 0; i < act.size(); ++i) act[i] = u(rng);
      const StepResult x = a->step(act, oa), y = b->step(act, ob);
      ra += x.reward, rb += y.reward;
      if (x.done() != y.done()) FAIL("the two copies diverged");
      if (x.done()) a->reset(t, oa), b->reset(t, ob);
    }
    CHECK(ra == rb);
    CHECK(oa == ob);
  }
  // Hopper: full flexion of every joint folds it up; the fall ends the episode.
  auto hopper = makeEnv("hopper", assetDir());
  Eigen::VectorXd o(hopper->spec().observations);
  hopper->reset(1, o);
  int steps = 0;
  StepResult r;
  for (; steps < 1000 && !r.done(); ++steps) r = hopper->step(Eigen::VectorXd::Ones(3), o);
  CHECK(r.terminated);
  CHECK(steps < 200);
  // A broken env file is refused by file and field.
  const std::string bad = tempFile("bad-env.json");
  std::ofstream(bad) << R"({"format": "sparring-env", "version": 1, "name": "x", "scene": "nowhere.json"})";
  CHECK_THROWS_WITH(loadLocomotionSpec(bad), Catch::Contains(bad) && Catch::Contains("scene") && Catch::Contains("not found"));
}

namespace {
// One constant observation, reward 1 every step, cut by the time limit after 5 steps
// and never terminated: the value of the state is 1 / (1 - gamma) only if the time
// limit is bootstrapped (as a terminal it would be the mean return-to-go, about 2.6).
class TimeLimitEnv : public Env {
 public:
  TimeLimitEnv() {
    spec_.name = "time-limit";
    spec_.observations = 1;
    spec_.actions = 1;
    spec_.low = Eigen::VectorXd::Constant(1, -1);
    spec_.high = Eigen::VectorXd::Constant(1, 1);
    spec_.maxSteps = 5;
  }
  const EnvSpec& spec() const override { return spec_; }
  void reset(uint64_t, Eigen::Ref<Eigen::VectorXd> o) override { steps_ = 0, o[0] = 1; }
  StepResult step(const Eigen::Ref<const Eigen::VectorXd>&, Eigen::Ref<Eigen::VectorXd> o) override {
    o[0] = 1;
    StepResult r;
    r.reward = 1;
    r.truncated = ++steps_ >= spec_.maxSteps;
    return r;
  }
  std::vector<std::string> stateNames() const override { return {"t"}; }
  std::vector<double> state() const override { return {double(steps_)}; }

 private:
  EnvSpec spec_;
  int steps_ = 0;
};
}  // namespace

TEST_CASE("time limits are bootstrapped: the critic learns the value past the cut", "[learning][trains]") {
  TrainerOptions c = TrainerOptions::defaults(Algorithm::Ppo);
  c.gamma = 0.9;
  c.iterationSteps = 500;
  c.totalSteps = 500 * 40;
  c.learningRate = 3e-3;
  c.annealLearningRate = false;
  c.normalizeObservations = c.normalizeRewards = false;
  Trainer t(c, [] { return std::make_unique<TimeLimitEnv>(); });
  while (t.steps() < c.totalSteps) t.iterate();
  Eigen::VectorXd v(1);
  t.value().infer(Eigen::VectorXd::Constant(1, 1), v);
  INFO("V = " << v[0] << " (bootstrapped: 10; as if terminal: about 2.6)");
  CHECK(v[0] == Approx(1 / (1 - c.gamma)).epsilon(0.1));
}

TEST_CASE("evaluatePolicy runs the mean action through the normalizer, episode after episode", "[learning]") {
  // Pendulum's return depends on the start, so compare with the same episodes by hand.
  PendulumEnv env;
  std::mt19937_64 rng(3);
  PolicyOptions pc;
  pc.hidden = {8};
  GaussianPolicy policy(3, env.spec().low, env.spec().high, pc, rng);
  RunningNormalizer norm(3);
  norm.mean() = Eigen::Vector3d(0.1, -0.2, 0.3);
  norm.variance() = Eigen::Vector3d(0.5, 2.0, 4.0);
  double byHand = 0;
  Eigen::VectorXd obs(3), x(3), mean(1), logStd(1);
  for (int e = 0; e < 3; ++e) {
    env.reset(mixSeed(9, 0xE7, e), obs);
    for (StepResult r; !r.done();) {
      norm.normalize(obs, x);
      policy.infer(x, mean, logStd);
      r = env.step(mean, obs);
      byHand += r.reward;
    }
  }
  CHECK(evaluatePolicy(policy, &norm, env, 3, 9) == Approx(byHand / 3).epsilon(1e-12));
  CHECK(evaluatePolicy(policy, nullptr, env, 3, 9) != Approx(byHand / 3).epsilon(1e-6));  // the normalizer matters
  CHECK(evaluatePolicy(policy, &norm, env, 3, 10) != Approx(byHand / 3).epsilon(1e-6));   // and the seed
}

TEST_CASE("PPO-CMA without mirroring drops negative advantages and still finds the optimum", "[learning][trains]") {
  double plain = 0;
  const auto stdPlain = quadraticStd(Algorithm::PpoCma, plain, 8000);
  INFO("final return " << plain << ", std from " << stdPlain.front() << " to a peak of "
                       << *std::max_element(stdPlain.begin(), stdPlain.end()));
  CHECK(plain > -5.0);  // from -50 at the start
  CHECK(*std::max_element(stdPlain.begin(), stdPlain.end()) > 2 * stdPlain.front());  // it widens too
}

TEST_CASE("the locomotion reward is forward velocity + alive bonus - control cost, as the env file says", "[learning]") {
  const auto file = nlohmann::json::parse(std::ifstream(assetPath("envs/hopper.json")));
  const double forward = file["reward"]["forward"], alive = file["reward"]["alive"], control = file["reward"]["control"];
  const double dt = file["frame_skip"].get<int>() / 250.0;  // scenes/hopper.json runs at 250 Hz
  auto env = makeEnv("hopper", assetDir());
  Eigen::VectorXd o(env->spec().observations);
  env->reset(2, o);
  const Eigen::Vector3d action(0.5, -2.0, 0.1);  // -2 is clipped to -1
  const double x0 = env->state()[0];
  const StepResult r = env->step(action, o);
  const double x1 = env->state()[0];
  REQUIRE_FALSE(r.done());
  CHECK(r.reward == Approx(forward * (x1 - x0) / dt + alive - control * (0.25 + 1.0 + 0.01)).epsilon(1e-12));
  // A fall: no alive bonus on the step that ends the episode.
  StepResult last;
  double xa = 0, xb = 0;
  for (int k = 0; k < 1000 && !last.done(); ++k) {
    xa = env->state()[0];
    last = env->step(Eigen::Vector3d::Ones(), o);
    xb = env->state()[0];
  }
  REQUIRE(last.terminated);
  CHECK(last.reward == Approx(forward * (xb - xa) / dt - control * 3).epsilon(1e-12));
}

TEST_CASE("an atomic write killed at any moment leaves the old file or the new one, never a torn one", "[learning]") {
  const std::string path = tempFile("atomic.json");
  const std::string before(4 << 20, 'a'), after(4 << 20, 'b');
  for (int attempt = 0; attempt < 6; ++attempt) {
    writeFileAtomically(path, before);
    const pid_t child = fork();
    REQUIRE(child >= 0);
    if (child == 0) {
      for (;;) writeFileAtomically(path, after);  // until killed
    }
    usleep(2000 + 3000 * attempt);  // kill at different points of a write
    kill(child, SIGKILL);
    int status = 0;
    waitpid(child, &status, 0);
    std::ifstream in(path, std::ios::binary);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    INFO("attempt " << attempt << ": " << text.size() << " bytes");
    CHECK((text == before || text == after));
  }
}

TEST_CASE("the boxer reach env draws the benchmark's targets and pays the hand's distance", "[learning]") {
  auto env = makeEnv("boxer-reach", assetDir());
  const EnvSpec& s = env->spec();
  REQUIRE(s.maxSteps == 30);
  CHECK(s.stepSeconds == Approx(1.0 / 30));
  Eigen::VectorXd obs(s.observations), again(s.observations);
  const int dofs = s.actions, hand = 2 * dofs, target = hand + 6, to = hand + 9, which = hand + 12;
  for (uint64_t seed : {4, 7}) {
    env->reset(seed, obs);
    // Even seeds reach with the left hand, odd with the right; the target lies in the
    // benchmark's region in front of the boxer.
    CHECK(obs[which] == (seed % 2 == 0 ? 1.0 : 0.0));
    CHECK(obs[which + 1] == (seed % 2 == 1 ? 1.0 : 0.0));
    CHECK(obs[target] > 0.2);
    CHECK(obs[target] < 0.55);
    CHECK(obs[target + 2] > 1.05);
    CHECK(obs[target + 2] < 1.8);
    CHECK((obs.segment(target, 3) - obs.segment(hand, 3) - obs.segment(to, 3)).norm() < 1e-12);
  }
  // Holding the ready pose: the reward is minus the hand's distance, the episode is cut
  // after 30 steps, and the same seed gives the same bits.
  env->reset(4, obs);
  const Eigen::VectorXd ready = Eigen::VectorXd::Zero(dofs);
  std::vector<double> rewards;
  StepResult r;
  for (int t = 0; t < 30; ++t) {
    r = env->step(ready, obs);
    CHECK(r.reward == Approx(-obs.segment(to, 3).norm()));
    rewards.push_back(r.reward);
    if (r.done()) break;
  }
  CHECK(rewards.size() == 30);
  CHECK(r.truncated);
  CHECK_FALSE(r.terminated);
  env->reset(4, again);
  for (int t = 0; t < 30; ++t) CHECK(env->step(ready, again).reward == rewards[t]);
  CHECK(again == obs);
}

TEST_CASE("a trained boxer reach policy moves the hand closer than holding still", "[learning][trains]") {
  TrainerOptions c = TrainerOptions::defaults(Algorithm::Ppo);
  c.envs = 4;
  c.iterationSteps = 2048;
  c.totalSteps = 10240;
  c.seed = 3;
  Trainer t(c, [] { return makeEnv("boxer-reach", assetDir()); });
  auto env = makeEnv("boxer-reach", assetDir());
  const double before = evaluatePolicy(t.policy(), &t.observationNormalizer(), *env, 10, 9);
  while (t.steps() < c.totalSteps) t.iterate();
  const double after = evaluatePolicy(t.policy(), &t.observationNormalizer(), *env, 10, 9);
  INFO("mean return of 10 episodes: " << before << " before, " << after << " after 10k steps");
  CHECK(after > before + 1);
}

TEST_CASE("the LLC paper's tasks reward tracking a target state with a survival bonus", "[learning][tasks]") {
  for (const char* name : {"hopper", "humanoid"}) {
    EnvOptions o;
    o.actionRepeat = 12;
    o.task = "walk";
    auto walk = makeEnv(name, assetDir(), o);
    o.task = "balance";
    auto balance = makeEnv(name, assetDir(), o);
    o.task = "standup";
    auto standup = makeEnv(name, assetDir(), o);
    const EnvSpec& s = walk->spec();
    INFO(name);
    CHECK(s.stepSeconds == Approx(0.096));
    CHECK(s.maxSteps == 83);  // 1000 steps of 0.008 s, as 0.096 s steps
    Eigen::VectorXd obs(s.observations), a = Eigen::VectorXd::Zero(s.actions);
    // Standing still at rest: balance pays nearly the whole bonus, dt per step; walk
    // pays less, as the 50-weighted velocity error of 1 m/s costs.
    walk->reset(1, obs), balance->reset(1, obs);
    const double walkReward = walk->step(a, obs).reward, balanceReward = balance->step(a, obs).reward;
    CHECK(balanceReward > 0.95 * s.stepSeconds);
    CHECK(balanceReward <= s.stepSeconds);
    CHECK(walkReward < balanceReward);
    CHECK(walkReward > 0);
    // Standup starts lying, is never ended early, and pays the negative cost.
    standup->reset(1, obs);
    CHECK(obs[0] < walk->state()[2] - 0.3);
    StepResult r;
    int steps = 0;
    do {
      r = standup->step(a, obs);
      ++steps;
      CHECK(r.reward < 0);
    } while (!r.done());
    CHECK(steps == 83);
    CHECK(r.truncated);
  }
  CHECK_THROWS_WITH(makeEnv("hopper", assetDir(), EnvOptions{.task = "dance"}), Catch::Contains("walk, run, walkbwd, balance, standup"));
  CHECK_THROWS_WITH(makeEnv("boxer-reach", assetDir(), EnvOptions{.task = "walk"}), Catch::Contains("has no task 'walk'"));
}
