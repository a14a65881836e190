// Data-parallel PPO: ranks in threads of one process stand in for an MPI job (the same
// Communicator interface), so the trainer's sharing is tested without mpirun; the MPI
// job itself is tested by lab_mpi_test.py.
#include <barrier>
#include <catch2/catch.hpp>
#include <thread>

#include "controllers/learning/pendulum_env.h"
#include "controllers/learning/trainer.h"

using namespace sparring;

namespace {

// K ranks over shared memory: each collective posts its buffer, waits for all, reads,
// and waits again before anyone reuses a buffer. Sums add in rank order on every rank.
class ThreadRanks {
 public:
  explicit ThreadRanks(int size) : barrier_(size), slots_(size), texts_(size) {
    for (int r = 0; r < size; ++r) ranks_.emplace_back(Rank(*this, r));
  }
  Communicator& rank(int r) { return ranks_[r]; }

 private:
  class Rank final : public Communicator {
   public:
    Rank(ThreadRanks& group, int rank) : group_(&group), rank_(rank) {}
    int rank() const override { return rank_; }
    int size() const override { return static_cast<int>(group_->slots_.size()); }
    void sum(double* data, long n) override {
      std::vector<double> total(n, 0.0);
      post(data);
      for (const double* other : group_->slots_)
        for (long i = 0; i < n; ++i) total[i] += other[i];
      group_->barrier_.arrive_and_wait();
      std::copy(total.begin(), total.end(), data);
    }
    void gather(const double* data, long n, double* out) override {
      post(data);
      for (size_t k = 0; k < group_->slots_.size(); ++k) std::copy(group_->slots_[k], group_->slots_[k] + n, out + k * n);
      group_->barrier_.arrive_and_wait();
    }
    void broadcast(double* data, long n) override {
      post(data);
      if (rank_ != 0) std::copy(group_->slots_[0], group_->slots_[0] + n, data);
      group_->barrier_.arrive_and_wait();
    }
    void broadcast(std::string& text) override {
      group_->texts_[rank_] = &text;
      group_->barrier_.arrive_and_wait();
      if (rank_ != 0) text = *group_->texts_[0];
      group_->barrier_.arrive_and_wait();
    }

   private:
    void post(const double* data) {
      group_->slots_[rank_] = data;
      group_->barrier_.arrive_and_wait();
    }
    ThreadRanks* group_;
    int rank_;
  };

  std::barrier<> barrier_;
  std::vector<const double*> slots_;
  std::vector<std::string*> texts_;
  std::vector<Rank> ranks_;
};

TrainerOptions pendulumConfig(Precision precision = Precision::Single) {
  TrainerOptions c = TrainerOptions::defaults(Algorithm::Ppo);
  c.precision = precision;
  c.envs = 4;
  c.iterationSteps = 1024;
  c.totalSteps = 8192;
  c.epochs = 4;
  c.seed = 7;
  return c;
}

std::unique_ptr<Env> pendulum() { return std::make_unique<PendulumEnv>(); }

double relativeDifference(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1e-300, b.cwiseAbs().maxCoeff());
}

struct RankResult {
  std::vector<IterationReport> reports;
  std::vector<Eigen::VectorXd> parameters;  // policy mean network after each iteration
  Eigen::VectorXd observationMean, observationVariance, value;
};

std::vector<RankResult> trainRanks(int ranks, int iterations, Precision precision) {
  ThreadRanks group(ranks);
  std::vector<RankResult> out(ranks);
  std::vector<std::thread> threads;
  for (int r = 0; r < ranks; ++r)
    threads.emplace_back([&, r] {
      Trainer t(pendulumConfig(precision), pendulum, group.rank(r));
      for (int i = 0; i < iterations; ++i) {
        out[r].reports.push_back(t.iterate());
        out[r].parameters.push_back(t.policy().meanParameters());
        if (i == 0) out[r].observationMean = t.observationNormalizer().mean(), out[r].observationVariance = t.observationNormalizer().variance();
      }
      out[r].value = t.value().parameters();
    });
  for (auto& t : threads) t.join();
  return out;
}

}  // namespace

TEST_CASE("two ranks train pendulum as one process with the same envs and seed does", "[learning][parallel]") {
  // In double precision only the split gradient sums round differently: measured 1.9e-16
  // after one iteration, 6.1e-16 after four. The single-precision update (the default)
  // rounds each rank's share in float: 6e-8 after two iterations, 3e-7 after four.
  const Precision precision = GENERATE(Precision::Double, Precision::Single);
  const bool exact = precision == Precision::Double;
  INFO((exact ? "double" : "single") << " precision");
  const int iterations = 4;
  Trainer one(pendulumConfig(precision), pendulum);
  RankResult single;
  for (int i = 0; i < iterations; ++i) {
    single.reports.push_back(one.iterate());
    single.parameters.push_back(one.policy().meanParameters());
    if (i == 0) single.observationMean = one.observationNormalizer().mean(), single.observationVariance = one.observationNormalizer().variance();
  }
  const auto ranks = trainRanks(2, iterations, precision);
  // The first iteration's experience comes before any update: the same bits (the same
  // envs, noise, episodes and scales, gathered from both ranks).
  CHECK(ranks[0].reports[0].meanReturn == single.reports[0].meanReturn);
  CHECK(ranks[0].reports[0].episodes == single.reports[0].episodes);
  CHECK(ranks[0].reports[0].steps == single.reports[0].steps);
  CHECK(ranks[0].observationMean == single.observationMean);
  CHECK(ranks[0].observationVariance == single.observationVariance);
  for (int i = 0; i < iterations; ++i) {
    // Both ranks hold the same networks after every iteration, bit for bit.
    CHECK(ranks[1].parameters[i] == ranks[0].parameters[i]);
    // The difference can grow through the experience it changes.
    const double d = relativeDifference(ranks[0].parameters[i], single.parameters[i]);
    INFO("iteration " << i + 1 << ": relative parameter difference " << d);
    CHECK(d < (exact ? (i == 0 ? 1e-14 : 1e-12) : 1e-6));
    CHECK(d > 0);  // not secretly one process: the split is real
  }
  CHECK(ranks[1].value == ranks[0].value);
  CHECK(relativeDifference(ranks[0].value, one.value().parameters()) < (exact ? 1e-12 : 1e-6));
}

TEST_CASE("a data-parallel job refuses what it cannot split before any work", "[learning][parallel]") {
  ThreadRanks group(2);
  TrainerOptions odd = pendulumConfig();
  odd.envs = 3;
  CHECK_THROWS_WITH(Trainer(odd, pendulum, group.rank(0)), Catch::Contains("--envs 3 cannot be split over 2 ranks"));
  const TrainerOptions cma = [] {
    TrainerOptions c = TrainerOptions::defaults(Algorithm::PpoCmaMirror);
    c.envs = 2;
    return c;
  }();
  CHECK_THROWS_WITH(Trainer(cma, pendulum, group.rank(0)), Catch::Contains("runs PPO only, not ppo-cma-m"));
}

TEST_CASE("shareFromRoot gives every rank rank 0's networks, moments, scales and counters", "[learning][parallel]") {
  ThreadRanks group(2);
  std::vector<Eigen::VectorXd> params(2), moments(2), scale(2);
  std::vector<long> iterations(2);
  std::vector<std::thread> threads;
  for (int r = 0; r < 2; ++r)
    threads.emplace_back([&, r] {
      Trainer t(pendulumConfig(), pendulum, group.rank(r));
      if (r == 0) {  // as if rank 0 alone had loaded a checkpoint
        t.policy().meanParameters().array() += 0.25;
        t.meanAdam().secondMoment().setConstant(3);
        t.observationNormalizer().mean().setConstant(-2);
        t.resumeAt(5, 5120);
      }
      t.shareFromRoot();
      params[r] = t.policy().meanParameters();
      moments[r] = t.meanAdam().secondMoment();
      scale[r] = t.observationNormalizer().mean();
      iterations[r] = t.iteration();
    });
  for (auto& t : threads) t.join();
  CHECK(params[1] == params[0]);
  CHECK(moments[1] == moments[0]);
  CHECK(moments[1][0] == 3);
  CHECK(scale[1] == scale[0]);
  CHECK(iterations[1] == 5);
}
