// A DDS peer for the multi-process tests, configured from the environment (CYCLONEDDS_URI,
// COVERBAL_DDS_DOMAIN, COVERBAL_DDS_PARTITION; COVERBAL_DDS_SECURITY_DIR/IDENTITY with the
// secure profile). Prints key=value results on stdout.
//   dds_peer host UTTERANCE FRAMES PERIOD_MS [CRASH_AFTER]
//       waits for the target, STARTs, publishes FRAMES frames, ENDs, then waits for the target's
//       joint state to echo the last frame (FakeRtLoop: q[0] = sequence). With CRASH_AFTER, it
//       kills itself with SIGKILL after that many frames (a host crash mid-utterance).
//       Exit 0: echo seen; 3: no target; 4: no echo.
//   dds_peer reach UTTERANCE [CRASH_AFTER]
//       waits for the target, STARTs (plan time 0 is 0.6 s ahead), publishes the reachable stream
//       of tests/support/reach_stream.hpp, each frame kLeadNs before its plan time, ENDs, then
//       reads the target's status until it reports IDLE after TRACKING (or 30 s pass). With
//       CRASH_AFTER, SIGKILL after that many frames. Exit 0: TRACKING then IDLE seen; 3: no
//       target; 4: not seen.
//   dds_peer rogue DURATION_MS
//       without waiting for anyone, STARTs and publishes frames at 100 Hz, and counts the status
//       and joint-state samples it can read. Exit 0 (the counts are the result).
#include <signal.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <thread>

#include "host/dds/host_link.hpp"
#include "tests/support/reach_stream.hpp"

namespace {

using namespace coverbal;

std::int64_t realtimeNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

frames::TaskFrame frame(std::uint64_t utterance, std::uint32_t seq) {
  frames::TaskFrame f;
  f.utterance_id = utterance;
  f.sequence = seq;
  f.plan_time_ns = std::int64_t{seq} * 10'000'000;
  f.arm[1].active = true;
  f.arm[1].p_WH = {0.3, -0.2, 0.001 * seq};
  f.arm[0].p_WH = {0.3 + 0.0001 * seq, 0.2, 0.0};
  return f;
}

int runHost(int argc, char** argv) {
  if (argc < 5) return 2;
  const std::uint64_t utterance = std::strtoull(argv[2], nullptr, 10);
  const int n = std::atoi(argv[3]);
  const int period_ms = std::atoi(argv[4]);
  const int crash_after = argc > 5 ? std::atoi(argv[5]) : -1;
  host::HostLink link(msgs::DdsSettings::fromEnvironment());
  if (!link.waitForTarget(20'000'000'000)) {
    std::printf("matched=0\n");
    return 3;
  }
  const bool acked = link.startUtterance(utterance, realtimeNs() + 100'000'000, 5'000'000'000);
  std::printf("matched=1 acked=%d\n", acked ? 1 : 0);
  std::fflush(stdout);
  for (int s = 1; s <= n; ++s) {
    link.publishFrame(frame(utterance, static_cast<std::uint32_t>(s)));
    if (s == crash_after) raise(SIGKILL);
    std::this_thread::sleep_for(std::chrono::milliseconds(period_ms));
  }
  link.endUtterance(utterance);
  long long accepted = -1;
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  bool echo = false;
  while (!echo && std::chrono::steady_clock::now() < end) {
    if (auto st = link.takeStatus()) accepted = static_cast<long long>(st->frames_accepted);
    if (auto js = link.takeJointState())
      echo = !js->position_rad.empty() && js->position_rad[0] == static_cast<double>(n);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (auto st = link.takeStatus()) accepted = static_cast<long long>(st->frames_accepted);
  std::printf("echo=%d status_frames_accepted=%lld\n", echo ? 1 : 0, accepted);
  return echo ? 0 : 4;
}

int runReach(int argc, char** argv) {
  if (argc < 3) return 2;
  const std::uint64_t utterance = std::strtoull(argv[2], nullptr, 10);
  const int crash_after = argc > 3 ? std::atoi(argv[3]) : -1;
  constexpr std::int64_t kLeadNs = 400'000'000;
  const testing::ReferenceRobot robot;
  host::HostLink link(msgs::DdsSettings::fromEnvironment());
  if (!link.waitForTarget(20'000'000'000)) {
    std::printf("matched=0\n");
    return 3;
  }
  const std::int64_t epoch = realtimeNs() + 600'000'000;
  const bool acked = link.startUtterance(utterance, epoch, 5'000'000'000);
  std::printf("matched=1 acked=%d\n", acked ? 1 : 0);
  std::fflush(stdout);
  bool saw_tracking = false, idle_after_tracking = false;
  std::uint8_t last_state = 255;
  long long accepted = -1;
  const auto watch = [&] {
    while (auto st = link.takeStatus()) {
      last_state = st->supervisor_state;
      accepted = static_cast<long long>(st->frames_accepted);
      if (last_state == coverbal_msgs_SUPERVISOR_TRACKING) saw_tracking = true;
      if (saw_tracking && last_state == coverbal_msgs_SUPERVISOR_IDLE) idle_after_tracking = true;
    }
  };
  for (int k = 0; k < testing::kReachFrames; ++k) {
    const frames::TaskFrame f = testing::reachFrame(robot.model, utterance, k);
    const std::int64_t send_at = epoch + f.plan_time_ns - kLeadNs;
    while (realtimeNs() < send_at) {
      watch();
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    link.publishFrame(f);
    if (k + 1 == crash_after) raise(SIGKILL);
  }
  link.endUtterance(utterance);
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (!idle_after_tracking && std::chrono::steady_clock::now() < end) {
    watch();
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  std::printf("saw_tracking=%d idle_after_tracking=%d status_frames_accepted=%lld last_state=%d\n",
              saw_tracking ? 1 : 0, idle_after_tracking ? 1 : 0, accepted, last_state);
  return idle_after_tracking ? 0 : 4;
}

int runRogue(int argc, char** argv) {
  if (argc < 3) return 2;
  const int duration_ms = std::atoi(argv[2]);
  host::HostLink link(msgs::DdsSettings::fromEnvironment());
  long long status = 0, joint_states = 0;
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(duration_ms);
  std::uint32_t seq = 0;
  link.startUtterance(77, realtimeNs(), 0);
  while (std::chrono::steady_clock::now() < end) {
    // A new utterance every 20 frames, so that a target which let one START through would also
    // accept its frames.
    const std::uint64_t utterance = 77 + seq / 20;
    if (seq % 20 == 0) link.startUtterance(utterance, realtimeNs(), 0);
    ++seq;
    link.publishFrame(frame(utterance, seq));
    while (link.takeStatus()) ++status;
    while (link.takeJointState()) ++joint_states;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::printf("status=%lld joint_states=%lld frames_sent=%u\n", status, joint_states, seq);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    if (argc >= 2 && std::string(argv[1]) == "host") return runHost(argc, argv);
    if (argc >= 2 && std::string(argv[1]) == "reach") return runReach(argc, argv);
    if (argc >= 2 && std::string(argv[1]) == "rogue") return runRogue(argc, argv);
  } catch (const std::exception& e) {
    std::printf("error=1\n");
    std::fprintf(stderr, "dds_peer: %s\n", e.what());
    return 5;
  }
  std::fprintf(stderr,
               "usage: dds_peer host UTTERANCE FRAMES PERIOD_MS [CRASH_AFTER] | reach UTTERANCE "
               "[CRASH_AFTER] | rogue DURATION_MS\n");
  return 2;
}
