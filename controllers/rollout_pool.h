#pragma once
// A fixed pool of worker threads for rollouts. run(count, fn) calls fn(index, worker)
// for every index, each on some worker; worker ids are stable, so each worker can
// own a simulation copy. The caller's thread is worker 0. Results must depend only
// on the index (not on the worker), which keeps parallel rollouts deterministic.
//
// A pool made with a spin time keeps its threads awake that long after a batch, waiting
// for the next: for callers that run many short batches back to back (an env step, a
// minibatch), where waking a sleeping thread (an idle virtual CPU most of all) costs
// more than the work. Spinning takes a core: the boxer's controllers, which share the
// machine with another controller, do not spin.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace sparring {

class RolloutPool {
 public:
  explicit RolloutPool(int threads, std::chrono::microseconds spin = std::chrono::microseconds(0));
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
  std::atomic<int> busy_{0};
  std::atomic<long> batch_{0};
  std::atomic<bool> quit_{false};
  std::chrono::microseconds spin_;
};

}  // namespace sparring
