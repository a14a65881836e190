// The learning update's single-precision path: both kernel sets against the double
// MLP, the same bits on every call, and a trainer whose update splits into chunks that
// gives the same networks at 1 and 2 threads and learns as the double update does.
#include <catch2/catch.hpp>
#include <random>

#include "controllers/learning/dense_kernels.h"
#include "controllers/learning/pendulum_env.h"
#include "controllers/learning/trainer.h"

using namespace sparring;

namespace {

Eigen::MatrixXd randomMatrix(int rows, int cols, std::mt19937_64& rng) {
  std::normal_distribution<double> n(0, 1);
  Eigen::MatrixXd m(rows, cols);
  for (int j = 0; j < cols; ++j)
    for (int i = 0; i < rows; ++i) m(i, j) = n(rng);
  return m;
}

// The kernel sets this machine can run.
std::vector<std::string> kernelSets() {
  std::vector<std::string> sets{"portable"};
  if (dense::selectKernels("avx2+fma")) sets.push_back("avx2+fma");
  return sets;
}

struct RestoreKernels {
  std::string name = dense::kernelName();
  ~RestoreKernels() { dense::selectKernels(name); }
};

double relativeError(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) { return (a - b).norm() / std::max(1e-12, b.norm()); }

}  // namespace

TEST_CASE("single-precision MLP passes match the double ones for every activation and kernel set", "[learning][dense]") {
  RestoreKernels restore;
  for (const std::string& kernels : kernelSets()) {
    REQUIRE(dense::selectKernels(kernels));
    for (Activation a : {Activation::Linear, Activation::Tanh, Activation::Relu, Activation::LeakyRelu, Activation::Swish}) {
      // Widths and a batch that are no multiples of the vector blocks: the remainders count.
      for (int batch : {1, 7, 64, 131}) {
        INFO(kernels << ", " << activationName(a) << ", batch " << batch);
        std::mt19937_64 rng(11);
        Mlp net({13, 37, 21, 5}, a, Activation::Linear);
        net.initOrthogonal(rng, 1.2, 0.8);
        net.parameters() += 0.1 * randomMatrix(net.parameterCount(), 1, rng);
        const Eigen::MatrixXd x = randomMatrix(13, batch, rng), dOut = randomMatrix(5, batch, rng);
        const Eigen::MatrixXd yDouble = net.forward(x);
        Eigen::VectorXd gDouble = Eigen::VectorXd::Zero(net.parameterCount());
        Eigen::MatrixXd dxDouble;
        net.backward(dOut, gDouble, &dxDouble);
        net.setPrecision(Precision::Single);
        const Eigen::MatrixXd ySingle = net.forward(x);
        Eigen::VectorXd gSingle = Eigen::VectorXd::Zero(net.parameterCount());
        Eigen::MatrixXd dxSingle;
        net.backward(dOut, gSingle, &dxSingle);
        CHECK(relativeError(ySingle, yDouble) < 2e-6);
        CHECK(relativeError(gSingle, gDouble) < 2e-5);
        CHECK(relativeError(dxSingle, dxDouble) < 2e-5);
        // The same inputs give the same bits again.
        const Eigen::MatrixXd again = net.forward(x);
        CHECK((again.array() == ySingle.array()).all());
        // backward adds to the gradient it is given.
        Eigen::VectorXd twice = gSingle;
        net.backward(dOut, twice);
        CHECK(relativeError(twice, 2 * gSingle) < 1e-6);
      }
    }
  }
}

TEST_CASE("the dense kernels' tanh and swish are accurate over the whole range", "[learning][dense]") {
  RestoreKernels restore;
  for (const std::string& kernels : kernelSets()) {
    REQUIRE(dense::selectKernels(kernels));
    INFO(kernels);
    std::vector<float> z, y(2001), s(2001);
    for (int k = -1000; k <= 1000; ++k) z.push_back(k * 0.02f);  // -20 .. 20
    dense::activate(Activation::Tanh, z.data(), y.data(), long(z.size()));
    dense::activate(Activation::Swish, z.data(), s.data(), long(z.size()));
    double worstTanh = 0, worstSwish = 0;
    for (size_t k = 0; k < z.size(); ++k) {
      worstTanh = std::max(worstTanh, std::abs(y[k] - std::tanh(double(z[k]))));
      const double swish = z[k] / (1 + std::exp(-double(z[k])));
      worstSwish = std::max(worstSwish, std::abs(s[k] - swish) / std::max(1.0, std::abs(swish)));
    }
    CHECK(worstTanh < 3e-7);
    CHECK(worstSwish < 1e-6);
  }
}

TEST_CASE("a sampled kernel set that the CPU lacks is refused, and a known one reports its name", "[learning][dense]") {
  RestoreKernels restore;
  CHECK_FALSE(dense::selectKernels("no-such-kernels"));
  REQUIRE(dense::selectKernels("portable"));
  CHECK(std::string(dense::kernelName()) == "portable");
}

namespace {

TrainerOptions pendulumConfig(Precision precision, int threads) {
  TrainerOptions c = TrainerOptions::defaults(Algorithm::Ppo);
  c.envs = 4;
  c.threads = threads;
  c.iterationSteps = 4096;
  c.minibatch = 256;  // 2 chunks of 128: the update runs side by side
  c.epochs = 10;
  c.gamma = 0.9;
  c.learningRate = 4e-3;
  c.totalSteps = 10 * 4096;
  c.precision = precision;
  return c;
}

}  // namespace

TEST_CASE("the chunked single-precision update gives the same networks at 1 and 2 threads", "[learning][dense]") {
  auto run = [](int threads) {
    Trainer t(pendulumConfig(Precision::Single, threads), [] { return std::make_unique<PendulumEnv>(); });
    t.iterate();
    t.iterate();
    return std::make_pair(Eigen::VectorXd(t.policy().meanParameters()), Eigen::VectorXd(t.value().parameters()));
  };
  const auto one = run(1), two = run(2);
  CHECK(one.first == two.first);
  CHECK(one.second == two.second);
}

TEST_CASE("PPO learns the pendulum as well in single precision as in double", "[learning][dense][trains]") {
  auto finalReturn = [](Precision p) {
    Trainer t(pendulumConfig(p, 2), [] { return std::make_unique<PendulumEnv>(); });
    double first = 0, last = 0;
    for (int i = 0; i < 10; ++i) {
      const double r = t.iterate().meanReturn;
      if (i == 0) first = r;
      last = r;
    }
    return std::make_pair(first, last);
  };
  const auto [firstDouble, lastDouble] = finalReturn(Precision::Double);
  const auto [firstSingle, lastSingle] = finalReturn(Precision::Single);
  INFO("double " << firstDouble << " -> " << lastDouble << ", single " << firstSingle << " -> " << lastSingle);
  // The first iteration's episodes come before any update; only the rounding of the
  // policy's batch forward pass (it draws the actions) differs.
  CHECK(firstSingle == Approx(firstDouble).epsilon(1e-6));
  CHECK(lastSingle > firstSingle + 200);
  CHECK(std::abs(lastSingle - lastDouble) < 0.25 * std::abs(lastDouble - firstDouble));
}
