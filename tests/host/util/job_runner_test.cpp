#include "host/util/job_runner.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <functional>
#include <stdexcept>
#include <thread>
#include <vector>

namespace {

using coverbal::util::JobRunner;

std::vector<std::function<void()>> squares(std::vector<long>& out) {
  std::vector<std::function<void()>> jobs;
  for (std::size_t i = 0; i < out.size(); ++i)
    jobs.emplace_back([&out, i] { out[i] = static_cast<long>(i * i); });
  return jobs;
}

TEST(JobRunner, RunsEveryJobOnceWithAndWithoutTheWorker) {
  for (unsigned workers : {0u, 1u}) {
    const JobRunner runner(workers);
    for (int batch = 0; batch < 50; ++batch) {  // the worker is reused batch after batch
      std::vector<long> out(37, -1);
      const auto jobs = squares(out);
      runner.run(jobs);
      for (std::size_t i = 0; i < out.size(); ++i) EXPECT_EQ(out[i], static_cast<long>(i * i));
    }
  }
}

TEST(JobRunner, UsesTheWorkerThread) {
  const JobRunner runner(1);
  const std::thread::id caller = std::this_thread::get_id();
  std::atomic<int> elsewhere{0};
  std::atomic<int> started{0};
  // Two jobs that each wait for the other to start: they finish only if they run concurrently.
  std::vector<std::function<void()>> jobs(2, [&] {
    if (std::this_thread::get_id() != caller) ++elsewhere;
    ++started;
    while (started.load() < 2) std::this_thread::yield();
  });
  runner.run(jobs);
  EXPECT_EQ(started.load(), 2);
  EXPECT_EQ(elsewhere.load(), 1);
}

TEST(JobRunner, RethrowsTheFirstFailureAfterAllJobsEnded) {
  for (unsigned workers : {0u, 1u}) {
    const JobRunner runner(workers);
    std::atomic<int> ran{0};
    std::vector<std::function<void()>> jobs;
    for (int i = 0; i < 8; ++i)
      jobs.emplace_back([&ran, i] {
        ++ran;
        if (i == 3) throw std::runtime_error("job 3");
        if (i == 6) throw std::logic_error("job 6");
      });
    try {
      runner.run(jobs);
      FAIL() << "no exception";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "job 3");
    }
    EXPECT_EQ(ran.load(), 8);
    // Still usable after a failure.
    std::vector<long> out(5, -1);
    runner.run(squares(out));
    EXPECT_EQ(out[4], 16);
  }
}

TEST(JobRunner, ConcurrentCallersEachGetTheirBatchDone) {
  const JobRunner runner(1);
  std::vector<std::thread> callers;
  std::atomic<int> wrong{0};
  for (int c = 0; c < 4; ++c)
    callers.emplace_back([&] {
      for (int batch = 0; batch < 20; ++batch) {
        std::vector<long> out(11, -1);
        runner.run(squares(out));
        for (std::size_t i = 0; i < out.size(); ++i)
          if (out[i] != static_cast<long>(i * i)) ++wrong;
      }
    });
  for (auto& t : callers) t.join();
  EXPECT_EQ(wrong.load(), 0);
}

}  // namespace

namespace {

TEST(JobRunner, EnvironmentAsksForOneThread) {
  ::setenv("COVERBAL_PLANNER_THREADS", "1", 1);
  EXPECT_EQ(JobRunner::defaultWorkers(), 0u);
  ::setenv("COVERBAL_PLANNER_THREADS", "2", 1);
  EXPECT_EQ(JobRunner::defaultWorkers(), 1u);
  ::unsetenv("COVERBAL_PLANNER_THREADS");
}

}  // namespace
