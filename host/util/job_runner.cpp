#include "host/util/job_runner.hpp"

#include <atomic>
#include <condition_variable>
#include <cstdlib>
#include <exception>
#include <mutex>
#include <string_view>
#include <thread>
#include <vector>

namespace coverbal::util {

struct JobRunner::State {
  std::mutex batch;  // one batch at a time (run() callers that find it taken run inline)
  std::mutex m;
  std::condition_variable wake, done;
  std::span<const std::function<void()>> jobs;
  std::vector<std::exception_ptr> errors;
  std::atomic<std::size_t> next{0};
  std::uint64_t generation = 0;  // batches handed to the worker
  bool worker_busy = false;
  bool stop = false;
  std::thread worker;

  // Takes jobs until none is left.
  void drain() {
    for (;;) {
      const std::size_t i = next.fetch_add(1, std::memory_order_relaxed);
      if (i >= jobs.size()) return;
      try {
        jobs[i]();
      } catch (...) {
        errors[i] = std::current_exception();
      }
    }
  }

  void loop() {
    std::uint64_t seen = 0;
    std::unique_lock<std::mutex> lock(m);
    for (;;) {
      wake.wait(lock, [&] { return stop || generation != seen; });
      if (stop) return;
      seen = generation;
      lock.unlock();
      drain();
      lock.lock();
      worker_busy = false;
      done.notify_all();
    }
  }
};

JobRunner::JobRunner(unsigned workers) : state_(std::make_unique<State>()) {
  if (workers > 0) state_->worker = std::thread([s = state_.get()] { s->loop(); });
}

JobRunner::~JobRunner() {
  if (state_->worker.joinable()) {
    {
      const std::lock_guard<std::mutex> lock(state_->m);
      state_->stop = true;
    }
    state_->wake.notify_all();
    state_->worker.join();
  }
}

unsigned JobRunner::defaultWorkers() {
  if (const char* e = std::getenv("COVERBAL_PLANNER_THREADS"); e != nullptr && *e != '\0')
    return std::string_view(e) == "1" ? 0u : 1u;  // 1: the calling thread alone
  return std::thread::hardware_concurrency() >= 2 ? 1u : 0u;
}

void JobRunner::run(std::span<const std::function<void()>> jobs) const {
  State& s = *state_;
  std::unique_lock<std::mutex> batch(s.batch, std::try_to_lock);
  if (!batch.owns_lock() || !s.worker.joinable() || jobs.size() < 2) {
    // Inline, with the same contract: every job runs, the first failure is rethrown at the end.
    std::exception_ptr first;
    for (const auto& job : jobs) {
      try {
        job();
      } catch (...) {
        if (!first) first = std::current_exception();
      }
    }
    if (first) std::rethrow_exception(first);
    return;
  }
  {
    const std::lock_guard<std::mutex> lock(s.m);
    s.jobs = jobs;
    s.errors.assign(jobs.size(), nullptr);
    s.next.store(0, std::memory_order_relaxed);
    s.worker_busy = true;
    ++s.generation;
  }
  s.wake.notify_one();
  s.drain();
  {
    std::unique_lock<std::mutex> lock(s.m);
    s.done.wait(lock, [&] { return !s.worker_busy; });
    s.jobs = {};
  }
  for (const std::exception_ptr& e : s.errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace coverbal::util
