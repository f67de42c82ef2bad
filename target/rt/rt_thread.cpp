#include "target/rt/rt_thread.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <thread>

namespace coverbal::target {

void LatencyHistogram::record(std::int64_t ns) {
  if (ns < 0) ns = 0;
  const std::int64_t b = std::min<std::int64_t>(ns / kBucketNs, kBuckets - 1);
  auto& cell = buckets_[static_cast<std::size_t>(b)];
  cell.store(cell.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
  count_.store(count_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
  if (ns > max_ns_.load(std::memory_order_relaxed)) max_ns_.store(ns, std::memory_order_relaxed);
}

std::int64_t LatencyHistogram::quantileNs(double p) const {
  std::uint64_t total = 0;
  for (const auto& c : buckets_) total += c.load(std::memory_order_relaxed);
  if (total == 0) return 0;
  const double want = p * static_cast<double>(total);
  std::uint64_t acc = 0;
  for (int i = 0; i < kBuckets; ++i) {
    acc += bucket(i);
    if (static_cast<double>(acc) >= want) return i == kBuckets - 1 ? maxNs() : (i + 1) * kBucketNs;
  }
  return maxNs();
}

void LatencyHistogram::clear() {
  for (auto& c : buckets_) c.store(0, std::memory_order_relaxed);
  count_.store(0);
  max_ns_.store(0);
}

RtThread::RtThread(RtThreadConfig config, Tickable& tickable, Clock& deadline_clock,
                   Clock* stamp_clock)
    : config_(config),
      tickable_(tickable),
      deadline_clock_(deadline_clock),
      stamp_clock_(stamp_clock ? *stamp_clock : deadline_clock) {
  if (config_.period_ns <= 0) throw std::invalid_argument("RtThread: period must be > 0 ns");
  if (config_.priority < 0 || config_.priority > 99)
    throw std::invalid_argument("RtThread: SCHED_FIFO priority must be 0 (off) or 1..99");
  if (config_.prefault_stack_bytes + (64 << 10) > config_.stack_bytes)
    throw std::invalid_argument("RtThread: prefault_stack_bytes must leave 64 KiB of the stack");
}

RtThread::~RtThread() {
  stop();
}

void RtThread::start() {
  if (joinable_) return;
  warnings_.clear();
  if (config_.lock_memory) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      mem_locked_ = true;
    } else {
      warnings_.push_back(std::string("mlockall refused (") + std::strerror(errno) +
                          "): pages may fault on the RT path; raise RLIMIT_MEMLOCK (ulimit -l) or "
                          "grant CAP_IPC_LOCK");
    }
  }
  pthread_attr_t attr;
  pthread_attr_init(&attr);
  pthread_attr_setstacksize(&attr, config_.stack_bytes);
  stop_.store(false);
  set_up_.store(false);
  running_.store(true);
  const int rc = pthread_create(&thread_, &attr, &RtThread::entry, this);
  pthread_attr_destroy(&attr);
  if (rc != 0) {
    running_.store(false);
    throw std::runtime_error(std::string("RtThread: cannot create the RT thread: ") +
                             std::strerror(rc));
  }
  joinable_ = true;
  while (!set_up_.load(std::memory_order_acquire)) std::this_thread::yield();
  for (const auto& w : warnings_) std::fprintf(stderr, "coverbal-target: warning: %s\n", w.c_str());
}

void RtThread::stop() {
  if (!joinable_) return;
  stop_.store(true);
  pthread_join(thread_, nullptr);
  joinable_ = false;
  running_.store(false);
}

void* RtThread::entry(void* self) {
  auto* t = static_cast<RtThread*>(self);
  t->setUp();
  t->loop();
  return nullptr;
}

namespace {
// Touches the stack pages the loop may use so they are resident (and locked) before it starts.
[[gnu::noinline]] void prefaultStack(std::size_t bytes) {
  constexpr std::size_t kChunk = 16 << 10;
  unsigned char buf[kChunk];
  for (std::size_t i = 0; i < kChunk; i += 4096) static_cast<volatile unsigned char*>(buf)[i] = 0;
  // Keep the frame (and its writes) alive across the recursion.
  asm volatile("" : : "r"(buf) : "memory");
  if (bytes > kChunk) prefaultStack(bytes - kChunk);
}

// Bytes of this thread's stack below the caller's frame. glibc carves static TLS out of the top
// of a thread's stack (ThreadSanitizer's per-thread state alone is several hundred KiB there), so
// the requested stack size is not what the loop gets. SIZE_MAX when the bounds are unknown.
[[gnu::noinline]] std::size_t stackBytesBelowHere() {
  pthread_attr_t attr;
  if (pthread_getattr_np(pthread_self(), &attr) != 0) return SIZE_MAX;
  void* low = nullptr;
  std::size_t size = 0;
  const int rc = pthread_attr_getstack(&attr, &low, &size);
  pthread_attr_destroy(&attr);
  if (rc != 0) return SIZE_MAX;
  const auto here = reinterpret_cast<std::uintptr_t>(__builtin_frame_address(0));
  const auto bottom = reinterpret_cast<std::uintptr_t>(low);
  return here > bottom ? here - bottom : 0;
}
}  // namespace

void RtThread::setUp() {
  if (config_.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(config_.cpu, &set);
    const int rc = pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
    if (rc != 0)
      warnings_.push_back("CPU affinity to CPU " + std::to_string(config_.cpu) + " refused (" +
                          std::strerror(rc) + "): the loop runs unpinned");
  }
  if (config_.priority > 0) {
    sched_param sp{};
    sp.sched_priority = config_.priority;
    const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
    if (rc == 0) {
      rt_sched_ = true;
    } else {
      warnings_.push_back(
          "SCHED_FIFO priority " + std::to_string(config_.priority) + " refused (" +
          std::strerror(rc) +
          "): the loop runs under the normal scheduler; grant CAP_SYS_NICE or an rtprio limit");
    }
  }
  std::size_t prefault = config_.prefault_stack_bytes;
  constexpr std::size_t kReserve = 64 << 10;  // for the frames of setUp, the loop and the tick
  const std::size_t available = stackBytesBelowHere();
  if (available != SIZE_MAX && prefault + kReserve > available) {
    prefault = available > kReserve ? available - kReserve : 0;
    warnings_.push_back("stack prefault clipped to " + std::to_string(prefault >> 10) +
                        " KiB of the requested " +
                        std::to_string(config_.prefault_stack_bytes >> 10) + " KiB: only " +
                        std::to_string(available >> 10) +
                        " KiB of the thread's stack are left below static TLS; raise stack_bytes");
  }
  if (prefault > 0) prefaultStack(prefault);
  set_up_.store(true, std::memory_order_release);
}

void RtThread::loop() {
  const std::int64_t period = config_.period_ns;
  std::int64_t deadline = deadline_clock_.nowNs() + period;
  std::uint64_t overruns = 0;
  while (!stop_.load(std::memory_order_relaxed)) {
    deadline_clock_.sleepUntilNs(deadline);
    const std::int64_t wake = deadline_clock_.nowNs();
    const TickTiming timing{deadline, wake - deadline, overruns};
    tickable_.tick(&stamp_clock_ == &deadline_clock_ ? wake : stamp_clock_.nowNs(), timing);
    const std::int64_t done = deadline_clock_.nowNs();
    wake_.record(wake - deadline);
    compute_.record(done - wake);
    ticks_.store(ticks_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
    deadline += period;
    if (done > deadline) {
      // Missed one or more deadlines: count them and resume on the next future one.
      const std::int64_t missed = (done - deadline) / period + 1;
      overruns += static_cast<std::uint64_t>(missed);
      deadline += missed * period;
      overruns_.store(overruns, std::memory_order_relaxed);
    }
  }
}

}  // namespace coverbal::target
