#include "bench/learning.h"

#include <cstdio>
#include <random>

#include "cli/shared_options.h"
#include "controllers/envs/env_registry.h"
#include "controllers/learning/adam.h"
#include "controllers/learning/dense_kernels.h"
#include "controllers/learning/trainer.h"
#include "controllers/learning/env.h"
#include "controllers/learning/vector_env.h"
#include "engine/scene_def.h"
#include "controllers/learning/gaussian_policy.h"
#include "controllers/learning/losses.h"
#include "bench/common.h"

namespace sparring::bench {

namespace {

struct NnOptions {
  int observations = 17, actions = 6, hidden = 64, layers = 2, batch = 512, repeats = 9;
  std::string activation = "tanh", json, precision = "single";
};

// Median seconds per call of fn over `repeats` timed blocks of `calls` calls.
template <class F>
double medianSeconds(int repeats, int calls, F&& fn) {
  std::vector<double> t;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = Clock::now();
    for (int c = 0; c < calls; ++c) fn();
    t.push_back(secondsSince(t0) / calls);
  }
  return median(t);
}

void runNn(const NnOptions& o) {
  Activation act;
  if (!parseActivation(o.activation, act)) throw std::invalid_argument("--activation: unknown '" + o.activation + "'");
  PolicyOptions c;
  c.hidden.assign(o.layers, o.hidden);
  c.activation = act;
  std::mt19937_64 rng(1);
  GaussianPolicy policy(o.observations, Eigen::VectorXd::Constant(o.actions, -1), Eigen::VectorXd::Constant(o.actions, 1), c, rng);
  Mlp value(std::vector<int>{o.observations, o.hidden, o.hidden, 1}, act);
  value.initOrthogonal(rng, 1, 1);
  const Precision precision = o.precision == "double" ? Precision::Double : Precision::Single;
  policy.setPrecision(precision);
  value.setPrecision(precision);
  std::normal_distribution<double> n(0, 1);
  Eigen::VectorXd x(o.observations), mean(o.actions), logStd(o.actions);
  for (int i = 0; i < x.size(); ++i) x[i] = n(rng);
  volatile double sink = 0;

  // A reference: the same matrix-vector products, with tanh, written out inline.
  const Mlp& net = policy.meanNet();
  std::vector<Eigen::MatrixXd> w;
  std::vector<Eigen::VectorXd> b;
  long off = 0;
  for (int l = 0; l < net.layers(); ++l) {
    const int out = net.widths()[l + 1], in = net.widths()[l];
    w.push_back(Eigen::Map<const Eigen::MatrixXd>(net.parameters().data() + off, out, in));
    off += long(out) * in;
    b.push_back(net.parameters().segment(off, out));
    off += out;
  }
  Eigen::VectorXd h1(o.hidden), h2(o.hidden), y(o.actions);
  const double rawGemv = medianSeconds(o.repeats, 20000, [&] {
    h1.noalias() = w[0] * x;
    h1 = (h1 + b[0]).array().tanh();
    Eigen::VectorXd* in = &h1;
    for (int l = 1; l + 1 < net.layers(); ++l) {
      h2.noalias() = w[l] * *in;
      h2 = (h2 + b[l]).array().tanh();
      in = &h2;
    }
    y.noalias() = w.back() * *in;
    y += b.back();
    sink = sink + y[0];
  });
  const double infer = medianSeconds(o.repeats, 20000, [&] {
    net.infer(x, mean);
    sink = sink + mean[0];
  });
  const double policyInfer = medianSeconds(o.repeats, 20000, [&] {
    policy.infer(x, mean, logStd);
    sink = sink + mean[0];
  });

  // One minibatch update of the policy (clipped surrogate) and the value network.
  Eigen::MatrixXd obs(o.observations, o.batch), actions(o.actions, o.batch);
  for (int j = 0; j < o.batch; ++j) {
    for (int i = 0; i < o.observations; ++i) obs(i, j) = n(rng);
    for (int i = 0; i < o.actions; ++i) actions(i, j) = n(rng) * 0.5;
  }
  Eigen::RowVectorXd adv(o.batch), ret(o.batch), oldLogp;
  for (int j = 0; j < o.batch; ++j) adv[j] = n(rng), ret[j] = n(rng);
  Eigen::MatrixXd m, s, dMean, dStd;
  policy.forward(obs, m, s);
  oldLogp = GaussianLogProb::value(actions, m, s);
  Adam meanAdam(policy.meanParameters().size(), {}), stdAdam(policy.stdParameters().size(), {}), valueAdam(value.parameterCount(), {});
  Eigen::VectorXd gMean, gStd, gValue;
  const double update = medianSeconds(o.repeats, 20, [&] {
    policy.forward(obs, m, s);
    const Eigen::RowVectorXd lp = GaussianLogProb::value(actions, m, s);
    Eigen::RowVectorXd dLogp, dV;
    clippedSurrogateLoss(lp, oldLogp, adv, 0.2, dLogp);
    GaussianLogProb::gradients(actions, m, s, dMean, dStd);
    gMean = Eigen::VectorXd::Zero(policy.meanParameters().size());
    gStd = Eigen::VectorXd::Zero(policy.stdParameters().size());
    gValue = Eigen::VectorXd::Zero(value.parameterCount());
    policy.backwardMean(dMean.array().rowwise() * dLogp.array(), gMean);
    policy.backwardStd(dStd.array().rowwise() * dLogp.array(), gStd);
    squaredErrorLoss(value.forward(obs).row(0), ret, dV);
    value.backward(dV, gValue);
    clipGradientNorm({&gMean, &gStd, &gValue}, 0.5);
    meanAdam.step(policy.meanParameters(), gMean);
    stdAdam.step(policy.stdParameters(), gStd);
    valueAdam.step(value.parameters(), gValue);
  });
  std::printf("nn: %d -> %d x %s (%s) -> %d, %ld policy-mean parameters; batch passes in %s precision (%s); medians of %d\n",
              o.observations, o.layers, std::to_string(o.hidden).c_str(), o.activation.c_str(), o.actions, net.parameterCount(),
              o.precision.c_str(), precision == Precision::Single ? dense::kernelName() : "Eigen", o.repeats);
  std::printf("  single state, the same GEMVs + tanh inline  %7.2f us  (reference)\n", rawGemv * 1e6);
  std::printf("  single state, Mlp::infer                    %7.2f us  (%.2fx the reference)\n", infer * 1e6, infer / rawGemv);
  std::printf("  single state, GaussianPolicy::infer         %7.2f us\n", policyInfer * 1e6);
  std::printf("  batch-%d update (policy + value, Adam)     %7.2f ms  (%.2f us per sample)\n", o.batch, update * 1e3,
              update * 1e6 / o.batch);
  writeJson(o.json, {{"observations", o.observations}, {"actions", o.actions}, {"hidden", o.hidden}, {"layers", o.layers},
                     {"floor_us", rawGemv * 1e6}, {"infer_us", infer * 1e6}, {"policy_infer_us", policyInfer * 1e6},
                     {"update_ms", update * 1e3}, {"batch", o.batch}});
}

struct EnvStepsOptions {
  std::string env = "hopper", assets, json;
  int envs = 1, threads = 1, steps = 20000, repeats = 5;
};

// Env steps per second with uniform random actions, through the trainer's VectorEnv
// (episodes reset automatically): the baseline for the Python envs' figures.
void runEnvSteps(const EnvStepsOptions& o) {
  const std::string assets = o.assets.empty() ? assetDir() : o.assets;
  VectorEnv envs([&] { return makeEnv(o.env, assets); }, o.envs, o.threads);
  const int actions = envs.spec().actions, perCall = o.envs;
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::MatrixXd a(actions, o.envs);
  envs.reset(1);
  const int calls = std::max(1, o.steps / perCall);
  const double seconds = medianSeconds(o.repeats, calls, [&] {
    for (int i = 0; i < a.size(); ++i) a.data()[i] = u(rng);
    envs.step(a);
  });
  const double stepsPerSecond = perCall / seconds;
  std::printf("envsteps %s: %d envs on %d threads, %.0f env steps/s (median of %d blocks of %d steps)\n", o.env.c_str(),
              o.envs, o.threads, stepsPerSecond, o.repeats, calls * perCall);
  writeJson(o.json, {{"env", o.env}, {"envs", o.envs}, {"threads", o.threads}, {"steps_per_s", stepsPerSecond}});
}

struct TrainBenchOptions {
  std::string env = "imitate", character = "mech", reference, assets, json;
  int iterations = 4, envs = 2;
};

// Training throughput with Publication II's PPO (the imitate preset): the update in
// double on one thread (the learning core before the float kernels) against single
// precision on one and two threads, measured in one run. The first iteration of each
// is a warm-up; the figures are medians over the rest.
void runTrainBench(const TrainBenchOptions& o) {
  const std::string assets = o.assets.empty() ? assetDir() : o.assets;
  EnvOptions env;
  env.character = o.character;
  env.reference = o.reference.empty() ? assets + "/../tests/data/mech-cycle.json" : o.reference;
  struct Variant {
    const char* name;
    Precision precision;
    int threads;
  };
  const Variant variants[] = {{"double, 1 thread", Precision::Double, 1},
                              {"single, 1 thread", Precision::Single, 1},
                              {"single, 2 threads", Precision::Single, 2}};
  std::printf("train %s%s%s: --preset sil (N 4096, 25 epochs of 256, 64x64), %d envs, medians of %d iterations after a warm-up, "
              "the variants in turns\n",
              o.env.c_str(), o.env == "imitate" ? " " : "", o.env == "imitate" ? o.character.c_str() : "", o.envs, o.iterations);
  // The variants take turns, an iteration each, so that the machine's slow and fast
  // moments fall on all of them alike.
  std::vector<std::unique_ptr<Trainer>> trainers;
  for (const Variant& v : variants) {
    TrainerOptions c = TrainerOptions::selfImitation();
    c.envs = o.envs;
    c.threads = v.threads;
    c.precision = v.precision;
    c.totalSteps = 1L << 40;
    trainers.push_back(std::make_unique<Trainer>(c, [&] { return makeEnv(o.env, assets, env); }));
  }
  const size_t n = trainers.size();
  std::vector<std::vector<double>> rate(n), update(n), envTime(n);
  for (int i = 0; i <= o.iterations; ++i)
    for (size_t k = 0; k < n; ++k) {
      const IterationReport r = trainers[k]->iterate();
      if (i == 0) continue;  // warm-up
      rate[k].push_back(trainers[k]->config().iterationSteps / r.seconds);
      update[k].push_back(r.seconds - r.envSeconds);
      envTime[k].push_back(r.envSeconds);
    }
  nlohmann::json out = nlohmann::json::array();
  const double baseline = median(update[0]);
  for (size_t k = 0; k < n; ++k) {
    const double steps = median(rate[k]), updateSeconds = median(update[k]);
    std::printf("  %-18s %7.0f steps/s  update %6.3f s per iteration (%.2fx faster)  env %.3f s\n", variants[k].name, steps,
                updateSeconds, baseline / updateSeconds, median(envTime[k]));
    out.push_back({{"variant", variants[k].name}, {"steps_per_s", steps}, {"update_s", updateSeconds}, {"env_s", median(envTime[k])},
                   {"update_speedup", baseline / updateSeconds}});
  }
  std::printf("  dense kernels: %s\n", dense::kernelName());
  writeJson(o.json, {{"env", o.env}, {"character", o.character}, {"kernels", dense::kernelName()}, {"variants", out}});
}

}  // namespace

void addLearningCommand(CLI::App& app) {
  {
    auto* cmd = app.add_subcommand("train", "Training steps/s with the imitate preset: the update in double vs single precision, 1 and 2 threads");
    static TrainBenchOptions o;
    cmd->add_option("--env", o.env, "Environment")->capture_default_str();
    cmd->add_option("--character", o.character, "imitate: the character")->capture_default_str();
    cmd->add_option("--reference", o.reference, "imitate: its cycle (default: the mech's test fixture)");
    cli::addAssets(*cmd, o.assets);
    cmd->add_option("--envs", o.envs, "Envs")->capture_default_str()->check(CLI::Range(1, 256));
    cmd->add_option("--iterations", o.iterations, "Timed iterations per variant")->capture_default_str()->check(CLI::Range(1, 1000));
    cmd->add_option("--json", o.json, "Also write the results to this JSON file");
    cmd->callback([] { runTrainBench(o); });
  }
  {
    auto* cmd = app.add_subcommand("envsteps", "Env steps/s of a lab env with random actions (the Python envs' baseline)");
    static EnvStepsOptions o;
    cmd->add_option("--env", o.env, "Environment")->capture_default_str();
    cli::addAssets(*cmd, o.assets);
    cmd->add_option("--envs", o.envs, "Envs stepped together")->capture_default_str()->check(CLI::Range(1, 4096));
    cli::addThreads(*cmd, o.threads, "Worker threads");
    cmd->add_option("--steps", o.steps, "Env steps per timed block")->capture_default_str()->check(CLI::Range(1, 100000000));
    cmd->add_option("--repeats", o.repeats, "Timed blocks (the median is reported)")->capture_default_str()->check(CLI::Range(1, 1000));
    cmd->add_option("--json", o.json, "Also write the result to this JSON file");
    cmd->callback([] { runEnvSteps(o); });
  }
  {
    auto* cmd = app.add_subcommand("nn", "Neural-network speed: single-state policy inference and a batch update");
    static NnOptions o;
    cmd->add_option("--observations", o.observations, "Observation size")->capture_default_str()->check(CLI::Range(1, 4096));
    cmd->add_option("--actions", o.actions, "Action size")->capture_default_str()->check(CLI::Range(1, 4096));
    cmd->add_option("--hidden", o.hidden, "Hidden width")->capture_default_str()->check(CLI::Range(1, 4096));
    cmd->add_option("--layers", o.layers, "Hidden layers")->capture_default_str()->check(CLI::Range(1, 16));
    cmd->add_option("--activation", o.activation, "tanh, relu, leaky_relu, swish, linear")->capture_default_str();
    cmd->add_option("--batch", o.batch, "Update batch size")->capture_default_str()->check(CLI::Range(1, 1 << 20));
    cmd->add_option("--repeats", o.repeats, "Timed repeats (the median is reported)")->capture_default_str()->check(CLI::Range(1, 1000));
    cmd->add_option("--json", o.json, "Also write the results to this JSON file");
    cmd->add_option("--precision", o.precision, "The batch passes' arithmetic: single or double")->capture_default_str()->check(CLI::IsMember({"single", "double"}));
    cmd->callback([] { runNn(o); });
  }
}

}  // namespace sparring::bench
