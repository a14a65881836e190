#include "controllers/rollout_pool.h"

#include <algorithm>

namespace sparring {

RolloutPool::RolloutPool(int threads) {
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
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return quit_ || batch_ != seen; });
      if (quit_) return;
      seen = batch_;
    }
    work(worker);
    {
      std::lock_guard lock(mutex_);
      if (--busy_ == 0) done_.notify_one();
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
  std::unique_lock lock(mutex_);
  done_.wait(lock, [&] { return busy_ == 0; });
  job_ = nullptr;
}

}  // namespace sparring
