#include "target/rt/rt_thread.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

namespace coverbal::target {
namespace {

struct Counter final : Tickable {
  std::atomic<int> n{0};
  std::atomic<std::int64_t> last_deadline{0};
  void tick(std::int64_t, const TickTiming& t) override {
    last_deadline.store(t.deadline_ns);
    n.fetch_add(1);
  }
};

TEST(LatencyHistogram, QuantilesFromBuckets) {
  LatencyHistogram h;
  for (int i = 0; i < 99; ++i) h.record(1500);  // bucket [1, 2) us
  h.record(50'000'000);                         // overflow
  EXPECT_EQ(h.count(), 100u);
  EXPECT_EQ(h.quantileNs(0.5), 2000);
  EXPECT_EQ(h.quantileNs(0.99), 2000);
  EXPECT_EQ(h.quantileNs(1.0), 50'000'000);
  EXPECT_EQ(h.maxNs(), 50'000'000);
  h.clear();
  EXPECT_EQ(h.quantileNs(0.5), 0);
}

// Simulated clock: the deadlines advance by exactly one period per tick.
TEST(RtThread, TicksAtAbsoluteDeadlinesOfTheClock) {
  SimulatedClock clock(1'000'000);
  Counter c;
  RtThreadConfig cfg;
  cfg.period_ns = 2'000'000;
  cfg.priority = 0;
  cfg.lock_memory = false;
  RtThread t(cfg, c, clock);
  t.start();
  while (c.n.load() < 100) std::this_thread::yield();
  t.stop();
  EXPECT_GE(t.ticks(), 100u);
  EXPECT_EQ(c.last_deadline.load() % 2'000'000, 1'000'000);
  EXPECT_EQ(t.wakeLatency().count(), t.ticks());
}

// Real clock, asking for SCHED_FIFO and CPU affinity: it runs whether or not the system grants
// them; refusals are warnings. (mlockall stays off here: locking a sanitizer's shadow memory
// would take the whole test process down.)
TEST(RtThread, RunsWithWarningsWhenRealtimeIsRefused) {
  PosixClock clock;
  Counter c;
  RtThreadConfig cfg;
  cfg.period_ns = 1'000'000;
  cfg.priority = 80;
  cfg.cpu = 0;
  cfg.lock_memory = false;
  RtThread t(cfg, c, clock);
  t.start();
  while (c.n.load() < 20) std::this_thread::yield();
  t.stop();
  EXPECT_GE(t.ticks(), 20u);
  if (!t.realtimeScheduling()) {
    bool mentioned = false;
    for (const auto& w : t.warnings()) mentioned |= w.find("SCHED_FIFO") != std::string::npos;
    EXPECT_TRUE(mentioned);
  }
  EXPECT_THROW(RtThread(RtThreadConfig{.period_ns = 0}, c, clock), std::invalid_argument);
}

// glibc puts static TLS at the top of the thread's stack, so a prefault sized to the requested
// stack would run into the guard page (it did under ThreadSanitizer, whose TLS is large). The
// prefault is clipped to what is left, with a warning, and the loop runs.
TEST(RtThread, PrefaultIsClippedToTheStackLeftBelowTls) {
  SimulatedClock clock(0);
  Counter c;
  RtThreadConfig cfg;
  cfg.priority = 0;
  cfg.lock_memory = false;
  cfg.stack_bytes = 320 << 10;
  cfg.prefault_stack_bytes = 256 << 10;  // exactly the 64 KiB reserve short of the request
  RtThread t(cfg, c, clock);
  t.start();
  while (c.n.load() < 10) std::this_thread::yield();
  t.stop();
  EXPECT_GE(t.ticks(), 10u);
  bool clipped = false;
  for (const auto& w : t.warnings())
    clipped |= w.find("stack prefault clipped") != std::string::npos;
  EXPECT_TRUE(clipped);
}

}  // namespace
}  // namespace coverbal::target
