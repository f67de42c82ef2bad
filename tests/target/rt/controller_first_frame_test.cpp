// ControllerStatus::first_frame_*: the RT loop stamps the tick that accepted the first frame of
// the newest START's utterance (tick time and the monotonic clock's), and a START resets them.
// What request -> first frame latency is measured with (tests/bench/dds/first_frame_bench).
// The monotonic clock is a SimulatedClock here, so every stamp is exact.
#include <gtest/gtest.h>

#include "hal/drives/ideal_drives.hpp"
#include "shared/config/hardware_config.hpp"
#include "target/rt/controller.hpp"
#include "tests/support/reach_stream.hpp"

namespace coverbal::target {
namespace {

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kT0 = 1'000'000 * kMs;  // tick time base (CLOCK_REALTIME on the robot)
constexpr std::int64_t kMono0 = 77'000 * kMs;  // a different, unrelated monotonic time base

struct Rig {
  testing::ReferenceRobot robot;
  hal::IdealDrives drives{robot.model, robot.rest};
  SimulatedClock mono{kMono0};
  Controller ctl;
  std::int64_t now = kT0;

  Rig() : ctl(robot.model, robot.hw, drives, config()) {}
  ControllerConfig config() {
    ControllerConfig c;
    c.monotonic_clock = &mono;
    return c;
  }
  // One tick; the monotonic clock moves on with the tick time (1 ms per tick).
  void tick(int n = 1) {
    for (int i = 0; i < n; ++i) {
      ctl.tick(now);
      now += kMs;
      mono.advanceNs(kMs);
    }
  }
  void command(msgs::CommandKind k, std::uint64_t id, std::int64_t epoch = 0) {
    msgs::UtteranceCommand c;
    c.kind = k;
    c.utterance_id = id;
    c.epoch_realtime_ns = epoch;
    ASSERT_TRUE(ctl.pushCommand(c));
  }
  frames::TaskFrame frame(std::uint64_t id, int k) {
    return testing::reachFrame(robot.model, id, k);
  }
};

TEST(ControllerFirstFrame, NothingStampedBeforeAnyStart) {
  Rig rig;
  rig.tick(5);
  const ControllerStatus s = rig.ctl.status();
  EXPECT_EQ(s.first_frame_utterance_id, 0u);
  EXPECT_EQ(s.first_frame_ns, 0);
  EXPECT_EQ(s.first_frame_monotonic_ns, 0);
  // A frame without a START is refused and stamps nothing.
  ASSERT_TRUE(rig.ctl.pushFrame(rig.frame(3, 0)));
  rig.tick();
  EXPECT_EQ(rig.ctl.status().first_frame_monotonic_ns, 0);
  EXPECT_EQ(rig.ctl.status().counters.frames_accepted, 0u);
}

TEST(ControllerFirstFrame, StampsTheTickThatAcceptedTheFirstFrameAndKeepsIt) {
  Rig rig;
  rig.tick(3);
  rig.command(msgs::CommandKind::kStart, 7, rig.now + 500 * kMs);
  rig.tick();
  ControllerStatus s = rig.ctl.status();
  EXPECT_EQ(s.first_frame_utterance_id, 7u) << "START names the utterance, nothing stamped yet";
  EXPECT_EQ(s.first_frame_ns, 0);
  EXPECT_EQ(s.first_frame_monotonic_ns, 0);

  // Another utterance's frame is refused: still pending.
  ASSERT_TRUE(rig.ctl.pushFrame(rig.frame(8, 0)));
  rig.tick(4);
  EXPECT_EQ(rig.ctl.status().first_frame_monotonic_ns, 0);

  // The first accepted frame: stamped with the tick it was taken in.
  ASSERT_TRUE(rig.ctl.pushFrame(rig.frame(7, 0)));
  const std::int64_t tick_ns = rig.now, mono_ns = rig.mono.nowNs();
  rig.tick();
  s = rig.ctl.status();
  EXPECT_EQ(s.counters.frames_accepted, 1u);
  EXPECT_EQ(s.first_frame_utterance_id, 7u);
  EXPECT_EQ(s.first_frame_ns, tick_ns);
  EXPECT_EQ(s.first_frame_monotonic_ns, mono_ns);

  // Later frames, END and the stop after it leave the stamp alone.
  for (int k = 1; k < 6; ++k) {
    ASSERT_TRUE(rig.ctl.pushFrame(rig.frame(7, k)));
    rig.tick(20);
  }
  rig.command(msgs::CommandKind::kEnd, 7);
  rig.command(msgs::CommandKind::kStop, 0);
  rig.tick(50);
  s = rig.ctl.status();
  EXPECT_EQ(s.counters.frames_accepted, 6u);
  EXPECT_EQ(s.first_frame_utterance_id, 7u);
  EXPECT_EQ(s.first_frame_ns, tick_ns);
  EXPECT_EQ(s.first_frame_monotonic_ns, mono_ns);

  // The bridge's copy (what the status topic carries) says the same.
  RtState rt;
  rig.ctl.pollState(&rt);
  EXPECT_EQ(rt.first_frame_utterance_id, 7u);
  EXPECT_EQ(rt.first_frame_realtime_ns, tick_ns);
  EXPECT_EQ(rt.first_frame_monotonic_ns, mono_ns);
}

TEST(ControllerFirstFrame, ANewStartResetsTheStampUntilItsOwnFirstFrame) {
  Rig rig;
  rig.tick(3);
  rig.command(msgs::CommandKind::kStart, 1, rig.now + 200 * kMs);
  ASSERT_TRUE(rig.ctl.pushFrame(rig.frame(1, 0)));
  rig.tick();  // START and its first frame in one tick: the START is taken first
  const ControllerStatus first = rig.ctl.status();
  EXPECT_EQ(first.first_frame_utterance_id, 1u);
  EXPECT_EQ(first.first_frame_ns, kT0 + 3 * kMs);
  EXPECT_EQ(first.first_frame_monotonic_ns, kMono0 + 3 * kMs);
  rig.tick(30);

  // The next utterance's START, with no frame yet: reset.
  rig.command(msgs::CommandKind::kStart, 2, rig.now + 200 * kMs);
  rig.tick(10);
  ControllerStatus s = rig.ctl.status();
  EXPECT_EQ(s.first_frame_utterance_id, 2u);
  EXPECT_EQ(s.first_frame_ns, 0);
  EXPECT_EQ(s.first_frame_monotonic_ns, 0);

  // A late frame of the previous utterance does not count for this one.
  frames::TaskFrame late = rig.frame(1, 1);
  ASSERT_TRUE(rig.ctl.pushFrame(late));
  rig.tick();
  EXPECT_EQ(rig.ctl.status().first_frame_monotonic_ns, 0);

  // A stale first frame (plan time long past) is refused: the next accepted one is the first.
  rig.command(msgs::CommandKind::kStart, 3, rig.now - 1000 * kMs);
  ASSERT_TRUE(rig.ctl.pushFrame(rig.frame(3, 0)));
  rig.tick();
  EXPECT_EQ(rig.ctl.status().first_frame_utterance_id, 3u);
  EXPECT_EQ(rig.ctl.status().first_frame_monotonic_ns, 0);
  EXPECT_GT(rig.ctl.status().counters.frames_rejected[static_cast<std::size_t>(FrameCheck::kStale)],
            0u);
  frames::TaskFrame fresh = rig.frame(3, 30);  // plan time 1.5 s: ahead of the tick's 1 s
  const std::int64_t tick_ns = rig.now, mono_ns = rig.mono.nowNs();
  ASSERT_TRUE(rig.ctl.pushFrame(fresh));
  rig.tick();
  s = rig.ctl.status();
  EXPECT_EQ(s.first_frame_utterance_id, 3u);
  EXPECT_EQ(s.first_frame_ns, tick_ns);
  EXPECT_EQ(s.first_frame_monotonic_ns, mono_ns);
}

}  // namespace
}  // namespace coverbal::target
