#include "controllers/rollout_pool.h"

#include <algorithm>

namespace sparring {

namespace {

// Spins until done() or the spin time has passed; true if done.
template <class Done>
bool spinUntil(std::chrono::microseconds spin, Done done) {
  if (spin.count() <= 0) return done();
  const auto until = std::chrono::steady_clock::now() + spin;
  for (int k = 0;; ++k) {
    if (done()) return true;
    if ((k & 63) == 63 && std::chrono::steady_clock::now() > until) return done();
#if defined(__x86_64__)
    __builtin_ia32_pause();
#endif
  }
}

}  // namespace

RolloutPool::RolloutPool(int threads, std::chrono::microseconds spin) : spin_(spin) {
  for (int w = 1; w < std::max(1, threads); ++w) helpers_.emplace_back([this, w] { helperLoop(w); });
}

RolloutPool::~RolloutPool() {
  {
    std::lock_guard lock(mutex_);
    quit_ = true;
  }
  wake_.notify_all();
  for (auto& t : helpers_) t.join();
}

void RolloutPool::work(int worker) {
  for (int i = next_.fetch_add(1); i < count_; i = next_.fetch_add(1)) (*job_)(i, worker);
}

void RolloutPool::helperLoop(int worker) {
  long seen = 0;
  for (;;) {
    if (!spinUntil(spin_, [&] { return quit_ || batch_.load() != seen; })) {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return quit_ || batch_.load() != seen; });
    }
    if (quit_) return;
    seen = batch_.load();
    work(worker);
    if (busy_.fetch_sub(1) == 1) {
      std::lock_guard lock(mutex_);  // the caller checks busy_ under the lock before it sleeps
      done_.notify_one();
    }
  }
}

void RolloutPool::run(int count, const std::function<void(int, int)>& fn) {
  if (helpers_.empty() || count <= 1) {
    for (int i = 0; i < count; ++i) fn(i, 0);
    return;
  }
  {
    std::lock_guard lock(mutex_);
    job_ = &fn;
    count_ = count;
    next_ = 0;
    busy_ = static_cast<int>(helpers_.size());
    ++batch_;
  }
  wake_.notify_all();
  work(0);
  if (!spinUntil(spin_, [&] { return busy_.load() == 0; })) {
    std::unique_lock lock(mutex_);
    done_.wait(lock, [&] { return busy_.load() == 0; });
  }
  job_ = nullptr;
}

}  // namespace sparring
