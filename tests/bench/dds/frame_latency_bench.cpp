// Host -> target one-way latency of a task-space frame over Cyclone DDS on loopback, measured
// between two processes: this process is the host (HostLink::publishFrame), a child process of
// this binary is the target (Bridge + a port standing in for the RT loop's handoff). The latency
// is from publishFrame to the frame's arrival in the RT handoff (RtPort::pushFrame), i.e. it
// includes the bridge's waitset wake-up, take and validation. Both sides read CLOCK_MONOTONIC
// (one machine), the frame carries its send time, the target echoes the measured latency back in
// its joint state; the next frame is sent when the echo is in (ping-pong, like ddsperf's ping).
// Reference in the same run: Cyclone's `ddsperf ping`/`pong` in waitset mode (it reports half
// the round trip), same profile, same machine. Also with DDS Security on (authentication,
// access control, encryption of our topics).
//   frame_latency_bench [--ddsperf_seconds=N] [google benchmark flags]
#include <benchmark/benchmark.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "host/dds/host_link.hpp"
#include "target/dds/bridge.hpp"
#include "tests/bench/percentile.hpp"
#include "tests/support/process.hpp"

extern char** environ;

namespace {

using namespace coverbal;

int g_ddsperf_seconds = 5;
// Frames per second BM_FrameOneWayLatency/0 achieved (one in flight; the next goes when the
// echo is in): the rate-matched ddsperf reference pings at this rate.
double g_frame_rate_hz = 0.0;

std::int64_t monoNs() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return std::int64_t{ts.tv_sec} * 1'000'000'000 + ts.tv_nsec;
}

std::int64_t realtimeNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// ---- target side (child process) ----

// Records, for the newest frame, its one-way latency: arrival here minus the send time it carries
// (plan_time_ns = send time - base, CLOCK_MONOTONIC).
class LatencyPort : public target::RtPort {
 public:
  explicit LatencyPort(std::int64_t base_ns) : base_ns_(base_ns) {}
  bool pushFrame(const frames::TaskFrame& f) override {
    latency_ns_.store(monoNs() - base_ns_ - f.plan_time_ns, std::memory_order_relaxed);
    seq_.store(f.sequence, std::memory_order_release);
    return true;
  }
  bool pushCommand(const msgs::UtteranceCommand&) override { return true; }
  bool pollState(target::RtState* out) override {
    const std::uint32_t seq = seq_.load(std::memory_order_acquire);
    if (seq == last_polled_) return false;
    last_polled_ = seq;
    out->num_joints = 3;
    out->q_rad[0] = seq;
    out->q_rad[1] = 0.0;
    out->q_rad[2] = static_cast<double>(latency_ns_.load(std::memory_order_relaxed));
    out->stamp_realtime_ns = realtimeNs();
    return true;
  }

 private:
  std::int64_t base_ns_;
  std::atomic<std::int64_t> latency_ns_{0};
  std::atomic<std::uint32_t> seq_{0};
  std::uint32_t last_polled_ = 0;
};

int runTarget(std::int64_t base_ns) {
  LatencyPort port(base_ns);
  target::BridgeConfig cfg;
  cfg.dds = msgs::DdsSettings::fromEnvironment();
  // The echo is not part of the measured latency; 1 kHz keeps its thread's wake-ups from
  // competing with the reader thread on a 2-core machine.
  cfg.state_period_ns = 1'000'000;
  cfg.dds.timing.frame_deadline_ns = 2'000'000'000;
  cfg.joint_names = {"seq", "unused", "latency_ns"};
  target::Bridge bridge(cfg, port);
  bridge.start();
  // Runs until the host closes our stdin (or kills us).
  char c;
  while (read(STDIN_FILENO, &c, 1) > 0) {
  }
  return 0;
}

// ---- host side ----

struct Child {
  pid_t pid = -1;
  int stdin_fd = -1;
  ~Child() {
    if (stdin_fd >= 0) close(stdin_fd);
    if (pid > 0) {
      int st;
      for (int i = 0; i < 300 && waitpid(pid, &st, WNOHANG) == 0; ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      if (waitpid(pid, &st, WNOHANG) == 0) {
        kill(pid, SIGKILL);
        waitpid(pid, &st, 0);
      }
    }
  }
};

std::unique_ptr<Child> spawnTarget(std::int64_t base_ns,
                                   const std::map<std::string, std::string>& env) {
  std::vector<std::string> env_strings;
  for (char** e = environ; *e; ++e) {
    const std::string kv = *e;
    if (!env.count(kv.substr(0, kv.find('=')))) env_strings.push_back(kv);
  }
  for (const auto& [k, v] : env) env_strings.push_back(k + "=" + v);
  std::vector<char*> envp;
  for (auto& s : env_strings) envp.push_back(s.data());
  envp.push_back(nullptr);
  std::string self = std::filesystem::read_symlink("/proc/self/exe"), mode = "--target",
              base = std::to_string(base_ns);
  char* argv[] = {self.data(), mode.data(), base.data(), nullptr};
  int fds[2];
  if (pipe(fds) != 0) return nullptr;
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, fds[0], STDIN_FILENO);
  posix_spawn_file_actions_addclose(&fa, fds[1]);
  auto child = std::make_unique<Child>();
  const int rc = posix_spawn(&child->pid, argv[0], &fa, nullptr, argv, envp.data());
  posix_spawn_file_actions_destroy(&fa);
  close(fds[0]);
  if (rc != 0) {
    close(fds[1]);
    return nullptr;
  }
  child->stdin_fd = fds[1];
  return child;
}

using bench::percentile;

std::string g_security_dir;

const std::string& securityDir() {
  if (g_security_dir.empty()) {
    g_security_dir =
        std::filesystem::temp_directory_path() / ("coverbal-bench-sec-" + std::to_string(getpid()));
    const std::string cmd =
        "toolchain/make-dds-security.sh '" + g_security_dir + "' bench >/dev/null";
    if (std::system(cmd.c_str()) != 0) g_security_dir.clear();
  }
  return g_security_dir;
}

void BM_FrameOneWayLatency(benchmark::State& state) {
  const bool secure = state.range(0) != 0;
  msgs::DdsSettings s;
  s.domain_id = 1 + static_cast<std::uint32_t>((getpid() + (secure ? 1 : 0)) % 200);
  s.partition = "bench";
  s.timing.frame_deadline_ns = 2'000'000'000;
  std::map<std::string, std::string> env = {{"COVERBAL_DDS_DOMAIN", std::to_string(s.domain_id)},
                                            {"COVERBAL_DDS_PARTITION", s.partition}};
  if (secure) {
    if (securityDir().empty()) {
      state.SkipWithError("toolchain/make-dds-security.sh failed (run from the repository root)");
      return;
    }
    s.config_uri = msgs::profileUri("loopback") + "," + msgs::profileUri("secure");
    ::setenv("COVERBAL_DDS_SECURITY_DIR", securityDir().c_str(), 1);
    ::setenv("COVERBAL_DDS_IDENTITY", "planner", 1);
    env["CYCLONEDDS_URI"] = s.config_uri;
    env["COVERBAL_DDS_SECURITY_DIR"] = securityDir();
    env["COVERBAL_DDS_IDENTITY"] = "target";
  } else {
    s.config_uri = msgs::profileUri("loopback");
    env["CYCLONEDDS_URI"] = s.config_uri;
  }
  const std::int64_t base = monoNs();
  auto child = spawnTarget(base, env);
  if (!child) {
    state.SkipWithError("could not start the target process");
    return;
  }
  host::HostLink link(s);
  if (!link.waitForTarget(30'000'000'000) || !link.startUtterance(1, realtimeNs(), 5'000'000'000)) {
    state.SkipWithError("target not matched");
    return;
  }
  frames::TaskFrame f;
  f.utterance_id = 1;
  f.arm[0].active = f.arm[1].active = true;
  f.arm[0].p_WH = {0.3, 0.2, 0.0};
  f.arm[1].p_WH = {0.3, -0.2, 0.0};
  std::uint32_t seq = 0;
  std::vector<double> latencies_us;
  latencies_us.reserve(1 << 16);
  // One frame in flight; returns its one-way latency (ns) or -1 when its echo did not come.
  auto ping = [&]() -> double {
    f.sequence = ++seq;
    f.plan_time_ns = monoNs() - base;
    link.publishFrame(f);
    const std::int64_t give_up = monoNs() + 1'000'000'000;
    // Blocking wait (no polling): on 2 cores a polling host would steal the target's CPU.
    for (std::int64_t now = monoNs(); now < give_up; now = monoNs()) {
      if (!link.waitForJointState(give_up - now)) continue;
      if (auto js = link.takeJointState();
          js && js->position_rad.size() == 3 && js->position_rad[0] == seq)
        return js->position_rad[2];
    }
    return -1.0;
  };
  for (int i = 0; i < 200; ++i) ping();  // warm-up: discovery settled, caches hot
  int lost = 0;
  const std::int64_t t0 = monoNs();
  for (auto _ : state) {
    const double ns = ping();
    if (ns < 0) {
      ++lost;
      state.SetIterationTime(1.0);
      continue;
    }
    state.SetIterationTime(ns * 1e-9);
    latencies_us.push_back(ns * 1e-3);
  }
  link.endUtterance(1);
  state.counters["median_us"] = percentile(latencies_us, 0.5);
  state.counters["p99_us"] = percentile(latencies_us, 0.99);
  state.counters["p99.9_us"] = percentile(latencies_us, 0.999);
  state.counters["lost"] = lost;
  const double rate_hz = static_cast<double>(state.iterations()) * 1e9 /
                         static_cast<double>(std::max<std::int64_t>(1, monoNs() - t0));
  state.counters["rate_hz"] = rate_hz;
  if (!secure) g_frame_rate_hz = rate_hz;
  state.SetLabel(secure ? "DDS Security on" : "no security");
}
BENCHMARK(BM_FrameOneWayLatency)->Arg(0)->Arg(1)->UseManualTime()->Unit(benchmark::kMicrosecond);

// Cyclone's ddsperf ping/pong, waitset mode, 256-byte samples (our frame is 248 bytes of XCDR1
// payload), same profile: the per-second "50%"/"99%" figures it prints (half round trip), median
// over the seconds of the run. Arg 0: ddsperf's own pace (the next ping as soon as the pong is
// in: ~30 us cycles, both processes stay hot on their CPUs). Arg 1: ping at the rate the frame
// benchmark achieved (its echo comes through the bridge's state thread, so it runs at ~1 kHz):
// every sample then finds the receiving thread asleep, as every frame at the robot's 20-50 Hz
// does; this is the like-for-like reference.
void BM_ReferenceDdsperfPingPong(benchmark::State& state) {
  const bool matched = state.range(0) != 0;
  const int rate_hz =
      matched ? static_cast<int>(std::lround(g_frame_rate_hz > 0 ? g_frame_rate_hz : 1000.0)) : 0;
  const std::string domain = std::to_string(1 + (getpid() + 2) % 200);
  const std::string secs = std::to_string(g_ddsperf_seconds);
  const std::map<std::string, std::string> env = {{"CYCLONEDDS_URI", msgs::profileUri("loopback")}};
  for (auto _ : state) {
    testing::ProcessResult pong;
    std::thread t([&] {
      pong = testing::runProcess({"/usr/bin/ddsperf", "-i", domain, "-D",
                                  std::to_string(g_ddsperf_seconds + 3), "pong", "waitset"},
                                 env);
    });
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    std::vector<std::string> ping_args = {"/usr/bin/ddsperf", "-i", domain, "-D", secs, "ping"};
    if (matched) ping_args.push_back(std::to_string(rate_hz) + "Hz");
    for (const char* a : {"size", "256", "waitset"}) ping_args.push_back(a);
    const auto ping = testing::runProcess(ping_args, env);
    t.join();
    std::vector<double> p50, p99;
    std::istringstream in(ping.out);
    std::string line;
    while (std::getline(in, line)) {
      const auto a = line.find(" 50% "), b = line.find(" 99% ");
      if (a == std::string::npos || b == std::string::npos) continue;
      p50.push_back(std::atof(line.c_str() + a + 5));
      p99.push_back(std::atof(line.c_str() + b + 5));
    }
    if (p50.empty()) {
      state.SkipWithError(("ddsperf printed no latency: " + ping.out).c_str());
      return;
    }
    state.counters["median_us"] = percentile(p50, 0.5);
    state.counters["p99_us"] = percentile(p99, 0.5);
    state.counters["seconds"] = static_cast<double>(p50.size());
    state.counters["rate_hz"] = rate_hz;
    state.SetLabel(matched ? "rate-matched to BM_FrameOneWayLatency/0" : "ddsperf's own pace");
    state.SetIterationTime(percentile(p50, 0.5) * 1e-6);
  }
}
BENCHMARK(BM_ReferenceDdsperfPingPong)
    ->Arg(0)
    ->Arg(1)
    ->Iterations(1)
    ->UseManualTime()
    ->Unit(benchmark::kMicrosecond);

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 3 && std::strcmp(argv[1], "--target") == 0) return runTarget(std::atoll(argv[2]));
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i) {
    if (std::strncmp(argv[i], "--ddsperf_seconds=", 18) == 0)
      g_ddsperf_seconds = std::max(3, std::atoi(argv[i] + 18));
    else
      args.push_back(argv[i]);
  }
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  if (!g_security_dir.empty()) std::filesystem::remove_all(g_security_dir);
  return 0;
}
