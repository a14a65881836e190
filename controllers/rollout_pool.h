#pragma once
// A fixed pool of worker threads for rollouts. run(count, fn) calls fn(index, worker)
// for every index, each on some worker; worker ids are stable, so each worker can
// own a simulation copy. The caller's thread is worker 0. Results must depend only
// on the index (not on the worker), which keeps parallel rollouts deterministic.
#include <atomic>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace sparring {

class RolloutPool {
 public:
  explicit RolloutPool(int threads);
  ~RolloutPool();
  RolloutPool(const RolloutPool&) = delete;
  RolloutPool& operator=(const RolloutPool&) = delete;

  int threads() const { return static_cast<int>(helpers_.size()) + 1; }
  void run(int count, const std::function<void(int index, int worker)>& fn);

 private:
  void helperLoop(int worker);
  void work(int worker);

  std::vector<std::thread> helpers_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  const std::function<void(int, int)>* job_ = nullptr;
  int count_ = 0;
  std::atomic<int> next_{0};
  int busy_ = 0;
  long batch_ = 0;
  bool quit_ = false;
};

}  // namespace sparring
