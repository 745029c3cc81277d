// A fixed set of threads that runs index-parallel loops: ParallelFor(count, task) calls
// task(i, worker) once for every i in [0, count), worker in [0, threads), and returns when
// all calls have returned. Indices are handed out dynamically, so which worker runs which
// index varies; callers make results depend on i only (the tuner's determinism rests on
// it). The calling thread is worker 0, so threads = 1 runs everything inline.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace identune::design::detail {

class WorkerPool {
 public:
  explicit WorkerPool(int threads) {
    for (int w = 1; w < threads; ++w) {
      helpers_.emplace_back([this, w](const std::stop_token& stop) { Serve(stop, w); });
    }
  }
  ~WorkerPool() {
    for (auto& t : helpers_) t.request_stop();
    {
      const std::lock_guard lock(mutex_);
      ++round_;
    }
    wake_.notify_all();
  }
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  int threads() const { return static_cast<int>(helpers_.size()) + 1; }

  /// Rethrows the first exception a task threw, after every worker has stopped.
  void ParallelFor(std::size_t count, const std::function<void(std::size_t, int)>& task) {
    if (helpers_.empty() || count < 2) {
      for (std::size_t i = 0; i < count; ++i) task(i, 0);
      return;
    }
    {
      const std::lock_guard lock(mutex_);
      task_ = &task;
      count_ = count;
      next_.store(0);
      busy_ = static_cast<int>(helpers_.size());
      error_ = nullptr;
      ++round_;
    }
    wake_.notify_all();
    Work(0);
    std::unique_lock lock(mutex_);
    done_.wait(lock, [this] { return busy_ == 0; });
    task_ = nullptr;
    if (error_) std::rethrow_exception(error_);
  }

 private:
  void Work(int worker) {
    for (;;) {
      const std::size_t i = next_.fetch_add(1);
      if (i >= count_) return;
      try {
        (*task_)(i, worker);
      } catch (...) {
        const std::lock_guard lock(mutex_);
        if (!error_) error_ = std::current_exception();
        next_.store(count_);
      }
    }
  }

  void Serve(const std::stop_token& stop, int worker) {
    std::uint64_t seen = 0;
    for (;;) {
      {
        std::unique_lock lock(mutex_);
        wake_.wait(lock, [&] { return round_ != seen; });
        seen = round_;
        if (stop.stop_requested()) return;
      }
      Work(worker);
      {
        const std::lock_guard lock(mutex_);
        --busy_;
      }
      done_.notify_one();
    }
  }

  std::mutex mutex_;
  std::condition_variable wake_, done_;
  const std::function<void(std::size_t, int)>* task_ = nullptr;
  std::size_t count_ = 0;
  std::atomic<std::size_t> next_{0};
  int busy_ = 0;
  std::uint64_t round_ = 0;
  std::exception_ptr error_;
  std::vector<std::jthread> helpers_;  // last: joined before the members they use go
};

}  // namespace identune::design::detail
