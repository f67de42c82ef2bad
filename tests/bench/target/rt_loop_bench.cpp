// The target's RT loop (docs/PERFORMANCE.md, "Target RT loop"):
//   BM_ControllerTick: one full Controller::tick for the whole robot — frame handoff, supervisor,
//     interpolation, DLS IK of both arms and the head, hand presets, joint limits, and
//     Cia402Drives::cycle (3 CiA 402 masters: SYNC, 14 RPDO encodes, 14 TPDO decodes, heartbeats
//     on the virtual CAN buses), 14 joints. Only the tick is timed; the 14 emulated drives answer
//     outside the timed interval (on the robot they are separate hardware). Every iteration's
//     time is kept: median_ns / p99_ns / max_ns are counters.
//   BM_WakeLatency1kHz: wake-up latency (wake - deadline) of target::RtThread at 1 kHz ticking
//     that whole stack, beside a bare clock_nanosleep(TIMER_ABSTIME) loop with the same
//     scheduling request (SCHED_FIFO 80 and mlockall when permitted; `sched_fifo` says which),
//     run in alternating blocks in this process so both see the same machine load. The ratio
//     counter is p99(RtThread) / p99(bare).
// Flags (before the Google Benchmark ones): --latency_ticks=N ticks per loop in total (default
// 20000 = 2 x 10 s), --latency_blocks=B alternations (default 10).
#include <benchmark/benchmark.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <time.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <thread>
#include <vector>

#include "target/rt/rt_thread.hpp"
#include "tests/bench/target/robot_rig.hpp"

namespace {

using namespace coverbal;
using bench::kMsNs;

int g_latency_ticks = 20000;
int g_latency_blocks = 10;
constexpr int kPriority = 80;

double quantile(std::vector<double>& v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t i = std::min(v.size() - 1, static_cast<std::size_t>(p * v.size()));
  return v[i];
}

void BM_ControllerTick(benchmark::State& state) {
  bench::RobotRig rig;
  rig.startTracking();
  std::vector<double> ns;
  ns.reserve(1 << 22);
  for (auto _ : state) {
    rig.feed();
    timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    rig.ctl.tick(rig.now_ns);
    clock_gettime(CLOCK_MONOTONIC, &t1);
    const double dt = static_cast<double>(target::toNs(t1) - target::toNs(t0));
    state.SetIterationTime(dt * 1e-9);
    if (ns.size() < ns.capacity()) ns.push_back(dt);
    rig.robot.step(rig.now_ns);
    rig.now_ns += kMsNs;
  }
  if (rig.ctl.state() != target::SupervisorState::kTracking) {
    state.SkipWithError("the controller left TRACKING during the run");
    return;
  }
  state.counters["joints"] = rig.drives.numJoints();
  state.counters["median_ns"] = quantile(ns, 0.5);
  state.counters["p99_ns"] = quantile(ns, 0.99);
  state.counters["max_ns"] = ns.empty() ? 0.0 : ns.back();
  state.counters["collision_ticks"] = static_cast<double>(rig.ctl.counters().ik_collision_ticks);
  state.counters["limited_ticks"] = static_cast<double>(rig.ctl.counters().limited_ticks);
}
BENCHMARK(BM_ControllerTick)->UseManualTime();

// RtThread's tickable: the whole stack on its own 1 ms time base (the blocks of the bare loop in
// between do not make the utterance stale), recording the wake-up latency RtThread measured.
struct StackTickable final : target::Tickable {
  bench::RobotRig& rig;
  std::vector<double>& wake_ns;
  explicit StackTickable(bench::RobotRig& r, std::vector<double>& w) : rig(r), wake_ns(w) {}
  // Ticks are recorded until `limit` samples are held (the main thread raises it per block).
  std::atomic<std::size_t> limit{0}, recorded{0};
  void tick(std::int64_t, const target::TickTiming& t) override {
    rig.feed();
    rig.ctl.tick(rig.now_ns, t);
    rig.robot.step(rig.now_ns);
    rig.now_ns += kMsNs;
    if (wake_ns.size() < limit.load(std::memory_order_acquire)) {
      wake_ns.push_back(static_cast<double>(t.wake_latency_ns));
      recorded.store(wake_ns.size(), std::memory_order_release);
    }
  }
};

// The reference: nothing but the absolute-deadline sleep and the same clock read.
bool bareLoop(int ticks, std::vector<double>& wake_ns) {
  bool fifo = false;
  std::thread th([&] {
    sched_param sp{};
    sp.sched_priority = kPriority;
    fifo = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp) == 0;
    target::PosixClock clock;
    std::int64_t deadline = clock.nowNs() + kMsNs;
    for (int i = 0; i < ticks; ++i) {
      clock.sleepUntilNs(deadline);
      const std::int64_t wake = clock.nowNs();
      wake_ns.push_back(static_cast<double>(wake - deadline));
      deadline += kMsNs;
      if (wake > deadline) deadline += ((wake - deadline) / kMsNs + 1) * kMsNs;  // as RtThread
    }
  });
  th.join();
  return fifo;
}

void BM_WakeLatency1kHz(benchmark::State& state) {
  bench::RobotRig rig;
  rig.startTracking();
  const int blocks = std::max(1, g_latency_blocks);
  const int per_block = std::max(1, g_latency_ticks / blocks);
  std::vector<double> bare, loop;
  bare.reserve(static_cast<std::size_t>(per_block) * blocks);
  loop.reserve(static_cast<std::size_t>(per_block) * blocks);
  bool bare_fifo = true, loop_fifo = true, locked = true;
  std::uint64_t overruns = 0;
  StackTickable tickable(rig, loop);
  target::PosixClock clock;
  for (auto _ : state) {
    for (int b = 0; b < blocks; ++b) {
      target::RtThreadConfig cfg;
      cfg.period_ns = kMsNs;
      cfg.priority = kPriority;
      target::RtThread th(cfg, tickable, clock);
      const std::size_t want = loop.size() + static_cast<std::size_t>(per_block);
      th.start();
      loop_fifo = loop_fifo && th.realtimeScheduling();
      locked = locked && th.memoryLocked();
      for (const auto& w : th.warnings())
        if (b == 0) std::fprintf(stderr, "rt_loop_bench: %s\n", w.c_str());
      tickable.limit.store(want, std::memory_order_release);
      while (tickable.recorded.load(std::memory_order_acquire) < want)
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
      th.stop();
      overruns += th.overruns();
      bare_fifo = bareLoop(per_block, bare) && bare_fifo;
    }
  }
  if (rig.ctl.state() != target::SupervisorState::kTracking) {
    state.SkipWithError("the controller left TRACKING during the run");
    return;
  }
  loop.resize(std::min(loop.size(), bare.size()));  // the same number of ticks each
  const double bare_max = *std::max_element(bare.begin(), bare.end());
  const double loop_max = *std::max_element(loop.begin(), loop.end());
  const double bare_p99 = quantile(bare, 0.99), loop_p99 = quantile(loop, 0.99);
  state.counters["ticks_each"] = static_cast<double>(bare.size());
  state.counters["bare_p50_us"] = quantile(bare, 0.5) * 1e-3;
  state.counters["bare_p99_us"] = bare_p99 * 1e-3;
  state.counters["bare_max_us"] = bare_max * 1e-3;
  state.counters["loop_p50_us"] = quantile(loop, 0.5) * 1e-3;
  state.counters["loop_p99_us"] = loop_p99 * 1e-3;
  state.counters["loop_max_us"] = loop_max * 1e-3;
  state.counters["p99_ratio"] = bare_p99 > 0 ? loop_p99 / bare_p99 : 0.0;
  state.counters["overruns"] = static_cast<double>(overruns);
  state.counters["sched_fifo"] = bare_fifo && loop_fifo ? 1 : 0;
  state.counters["mlockall"] = locked ? 1 : 0;
  if (!(bare_fifo && loop_fifo))
    std::fprintf(stderr,
                 "rt_loop_bench: SCHED_FIFO refused: both loops ran under the normal scheduler\n");
}
BENCHMARK(BM_WakeLatency1kHz)->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  std::vector<char*> rest;
  for (int i = 0; i < argc; ++i) {
    if (std::strncmp(argv[i], "--latency_ticks=", 16) == 0)
      g_latency_ticks = std::max(1, std::atoi(argv[i] + 16));
    else if (std::strncmp(argv[i], "--latency_blocks=", 17) == 0)
      g_latency_blocks = std::max(1, std::atoi(argv[i] + 17));
    else
      rest.push_back(argv[i]);
  }
  int n = static_cast<int>(rest.size());
  benchmark::Initialize(&n, rest.data());
  if (benchmark::ReportUnrecognizedArguments(n, rest.data())) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
