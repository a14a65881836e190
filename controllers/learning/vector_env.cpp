#include "controllers/learning/vector_env.h"

#include <chrono>
#include <mutex>
#include <stdexcept>


namespace sparring {

uint64_t mixSeed(uint64_t a, uint64_t b, uint64_t c) {
  uint64_t x = a * 0x9E3779B97F4A7C15ull ^ (b + 0x632BE59BD9B4E019ull) * 0xBF58476D1CE4E5B9ull ^ (c + 1) * 0x94D049BB133111EBull;
  x ^= x >> 30;
  x *= 0xBF58476D1CE4E5B9ull;
  x ^= x >> 27;
  x *= 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

VectorEnv::VectorEnv(const Factory& make, int count, int threads, int first) : first_(first) {
  if (count < 1) throw std::invalid_argument("a vector env needs at least one env");
  for (int i = 0; i < count; ++i) envs_.push_back(make());
  // Steps follow each other every few tens of microseconds: the threads spin between them.
  pool_ = std::make_unique<RolloutPool>(std::max(1, std::min(threads, count)), std::chrono::microseconds(2000));
  const EnvSpec& s = spec();
  obs_ = Eigen::MatrixXd::Zero(s.observations, count);
  final_ = obs_;
  results_.resize(count);
  running_.resize(count);
  episodes_.assign(count, 0);
}

void VectorEnv::reset(uint64_t seed) {
  seed_ = seed;
  for (int i = 0; i < count(); ++i) {
    episodes_[i] = 0;
    running_[i] = {};
    envs_[i]->reset(mixSeed(seed_, first_ + i, episodes_[i]), obs_.col(i));
  }
  finished_.clear();
}

void VectorEnv::step(const Eigen::MatrixXd& actions) {
  if (actions.rows() != spec().actions || actions.cols() != count()) throw std::invalid_argument("vector env: wrong action shape");
  const auto t0 = std::chrono::steady_clock::now();
  pool_->run(count(), [&](int i, int) {
    Env& env = *envs_[i];
    results_[i] = env.step(actions.col(i), obs_.col(i));
    if (results_[i].done()) {
      final_.col(i) = obs_.col(i);
      env.reset(mixSeed(seed_, first_ + i, episodes_[i] + 1), obs_.col(i));
    }
  });
  stepSeconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (int i = 0; i < count(); ++i) {
    running_[i].reward += results_[i].reward;
    ++running_[i].length;
    if (results_[i].done()) {
      running_[i].lowReward = results_[i].terminated && results_[i].lowReward;
      running_[i].fell = results_[i].terminated && !results_[i].lowReward;
      running_[i].timeLimit = !results_[i].terminated;
      finished_.push_back(running_[i]);
      running_[i] = {};
      ++episodes_[i];
    }
  }
}

std::vector<EpisodeRecord> VectorEnv::takeFinishedEpisodes() {
  std::vector<EpisodeRecord> out;
  out.swap(finished_);
  return out;
}

}  // namespace sparring
