// A second thread for the host planner's independent jobs: the forward model's preparation
// estimates of the gestures of an utterance, the feasibility scans of the two arms. Host only
// (it starts a thread and locks); nothing on the target's RT path uses it.
#pragma once

#include <functional>
#include <memory>
#include <span>

namespace coverbal::util {

class JobRunner {
 public:
  // workers = 0: every job runs on the calling thread. At most one worker thread is started
  // (the planner's jobs come in small batches; the host PC has at least two cores).
  explicit JobRunner(unsigned workers = defaultWorkers());
  ~JobRunner();
  JobRunner(const JobRunner&) = delete;
  JobRunner& operator=(const JobRunner&) = delete;

  // Runs every job once, on the calling thread and the worker, and returns when all are done.
  // The jobs must not depend on one another (any order, any thread). An exception thrown by a
  // job is rethrown here once all have ended (the one of the lowest index). While another
  // thread's batch runs, this batch runs on the calling thread alone.
  void run(std::span<const std::function<void()>> jobs) const;

  // 1 where the machine has two or more hardware threads, else 0; the environment variable
  // COVERBAL_PLANNER_THREADS=1 asks for 0 (one thread: profiling, a busy or single-core host),
  // any other value for 1.
  static unsigned defaultWorkers();

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace coverbal::util
