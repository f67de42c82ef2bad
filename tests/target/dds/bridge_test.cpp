// The bridge between DDS and the RT loop, with a host in the same process: frames and state
// flow, bad samples are rejected and counted before the RT loop, a stalled or vanished stream
// becomes the supervisor's stream timeout, and a new host is accepted afterwards.
#include "target/dds/bridge.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <thread>

#include "host/dds/host_link.hpp"
#include "tests/support/dds_test_support.hpp"
#include "tests/support/fake_rt_loop.hpp"
#include "tests/support/wait_until.hpp"

namespace coverbal::target {
namespace {

using msgs::CommandKind;
using testing::FakeRtLoop;
using testing::waitUntil;

std::int64_t realtimeNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

frames::TaskFrame frame(std::uint64_t utterance, std::uint32_t seq) {
  frames::TaskFrame f;
  f.utterance_id = utterance;
  f.sequence = seq;
  f.plan_time_ns = std::int64_t{seq} * 20'000'000;
  f.arm[0].active = true;
  f.arm[0].p_WH = {0.3 + 0.001 * seq, 0.2, 0.0};
  f.arm[0].hand = frames::HandShape::kPointing;
  f.gaze_active = true;
  return f;
}

std::uint64_t get(const std::atomic<std::uint64_t>& c) {
  return c.load();
}

class BridgeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    settings_ = testing::uniqueDdsSettings();
    // Generous for the flow tests (sanitizer builds, loaded machine); timeout tests set their own.
    testing::tolerantTiming(&settings_);
  }
  void startBridge() {
    BridgeConfig cfg;
    cfg.dds = settings_;
    for (int i = 0; i < 14; ++i) cfg.joint_names.push_back("joint_" + std::to_string(i));
    bridge_ = std::make_unique<Bridge>(cfg, loop_);
    bridge_->start();
    host_ = std::make_unique<host::HostLink>(settings_);
    ASSERT_TRUE(host_->waitForTarget(10'000'000'000));
  }
  // Sends with a short pause: the reader keeps the newest 8 frames, a test must not overrun it.
  void send(const frames::TaskFrame& f) {
    ASSERT_TRUE(host_->publishFrame(f));
    std::this_thread::sleep_for(std::chrono::milliseconds(3));
  }
  const BridgeCounters& counters() { return bridge_->counters(); }

  msgs::DdsSettings settings_;
  FakeRtLoop loop_;
  std::unique_ptr<Bridge> bridge_;
  std::unique_ptr<host::HostLink> host_;
};

TEST_F(BridgeTest, FramesReachTheRtLoopAndStateComesBack) {
  startBridge();
  ASSERT_TRUE(host_->startUtterance(1, realtimeNs() + 200'000'000));
  for (std::uint32_t s = 1; s <= 20; ++s) send(frame(1, s));
  ASSERT_TRUE(host_->endUtterance(1));
  ASSERT_TRUE(waitUntil([&] { return loop_.frames().size() == 20; }));
  const auto got = loop_.frames();
  for (std::uint32_t s = 1; s <= 20; ++s) {
    EXPECT_EQ(got[s - 1].sequence, s);
    EXPECT_EQ(got[s - 1].arm[0].p_WH, frame(1, s).arm[0].p_WH);
    EXPECT_EQ(got[s - 1].arm[0].hand, frames::HandShape::kPointing);
  }
  ASSERT_TRUE(waitUntil([&] { return loop_.countCommands(CommandKind::kEnd) == 1; }));
  const auto cmds = loop_.commands();
  ASSERT_GE(cmds.size(), 1u);
  EXPECT_EQ(cmds[0].kind, CommandKind::kStart);
  EXPECT_EQ(cmds[0].utterance_id, 1u);

  // State back to the host: the joint state echoes the newest frame, the status counts.
  std::optional<host::JointStateSample> js;
  ASSERT_TRUE(waitUntil([&] {
    if (auto j = host_->takeJointState()) js = j;
    return js && js->position_rad.size() == 14 && js->position_rad[0] == 20.0;
  }));
  EXPECT_EQ(js->name.size(), 14u);
  EXPECT_EQ(js->name[13], "joint_13");
  EXPECT_DOUBLE_EQ(js->position_rad[1], frame(1, 20).arm[0].p_WH.x());
  EXPECT_GT(js->stamp_realtime_ns, 0);
  std::optional<coverbal_msgs_ControllerStatus> st;
  ASSERT_TRUE(waitUntil([&] {
    if (auto s = host_->takeStatus()) st = s;
    return st && st->frames_accepted == 20;
  }));
  EXPECT_EQ(st->supervisor_state, coverbal_msgs_SUPERVISOR_TRACKING);
  EXPECT_EQ(st->frames_rejected, 0u);
  EXPECT_EQ(st->last_sequence, 20u);
  EXPECT_EQ(get(counters().stream_timeouts), 0u);
}

TEST_F(BridgeTest, BadFramesAreRejectedAndCountedBeforeTheRtLoop) {
  startBridge();
  ASSERT_TRUE(host_->startUtterance(1, realtimeNs()));
  send(frame(1, 1));
  frames::TaskFrame nan = frame(1, 2);
  nan.arm[1].p_WH.z() = std::numeric_limits<double>::quiet_NaN();
  send(nan);
  send(frame(1, 1));  // out of order (repeated sequence)
  send(frame(9, 5));  // utterance 9 never started
  frames::TaskFrame hand = frame(1, 3);
  hand.arm[0].hand = static_cast<frames::HandShape>(7);
  send(hand);
  frames::TaskFrame far = frame(1, 4);
  far.arm[0].p_WH = {0.0, 5.0, 0.0};
  send(far);
  send(frame(1, 5));
  ASSERT_TRUE(waitUntil([&] { return get(counters().frames_received) == 7; }));
  ASSERT_TRUE(waitUntil([&] { return loop_.frames().size() == 2; }));
  const auto got = loop_.frames();
  EXPECT_EQ(got[0].sequence, 1u);
  EXPECT_EQ(got[1].sequence, 5u);
  EXPECT_EQ(get(counters().frames_accepted), 2u);
  EXPECT_EQ(get(counters().frames_rejected), 5u);
  auto reason = [&](RejectReason r) {
    return get(counters().rejected_by_reason[static_cast<std::size_t>(r)]);
  };
  auto check = [&](msgs::FrameCheck c) {
    return get(counters().frame_check[static_cast<std::size_t>(c)]);
  };
  EXPECT_EQ(reason(RejectReason::kMalformed), 3u);
  EXPECT_EQ(reason(RejectReason::kOutOfOrder), 1u);
  EXPECT_EQ(reason(RejectReason::kNotRunning), 1u);
  EXPECT_EQ(check(msgs::FrameCheck::kNonFinite), 1u);
  EXPECT_EQ(check(msgs::FrameCheck::kBadHandShape), 1u);
  EXPECT_EQ(check(msgs::FrameCheck::kOutOfWorkspace), 1u);
  // The host sees the rejections in the status.
  std::optional<coverbal_msgs_ControllerStatus> st;
  ASSERT_TRUE(waitUntil([&] {
    if (auto s = host_->takeStatus()) st = s;
    return st && st->frames_rejected == 5;
  }));
}

TEST_F(BridgeTest, FramesWithoutStartNeverReachTheRtLoop) {
  startBridge();
  for (std::uint32_t s = 1; s <= 5; ++s) send(frame(3, s));
  ASSERT_TRUE(waitUntil([&] { return get(counters().frames_received) == 5; }));
  EXPECT_EQ(get(counters().rejected_by_reason[static_cast<std::size_t>(RejectReason::kNotRunning)]),
            5u);
  EXPECT_TRUE(loop_.frames().empty());
}

TEST_F(BridgeTest, FullHandoffDropsAreCounted) {
  startBridge();
  loop_.refuseFrames(true);
  ASSERT_TRUE(host_->startUtterance(1, realtimeNs()));
  send(frame(1, 1));
  send(frame(1, 2));
  ASSERT_TRUE(waitUntil([&] {
    return get(counters()
                   .rejected_by_reason[static_cast<std::size_t>(RejectReason::kHandoffFull)]) == 2;
  }));
}

TEST_F(BridgeTest, BadAndDuplicateCommandsAreRejected) {
  startBridge();
  ASSERT_TRUE(host_->startUtterance(4, realtimeNs()));
  ASSERT_TRUE(host_->startUtterance(4, realtimeNs()));  // duplicate START of the running utterance
  ASSERT_TRUE(host_->startUtterance(5, 0));             // no epoch
  ASSERT_TRUE(waitUntil([&] { return get(counters().commands_received) == 3; }));
  ASSERT_TRUE(waitUntil([&] { return get(counters().commands_rejected) == 2; }));
  EXPECT_EQ(loop_.countCommands(CommandKind::kStart), 1);
}

TEST_F(BridgeTest, DeadlineMissDuringAnUtteranceIsAStreamTimeout) {
  settings_.timing.frame_deadline_ns = 100'000'000;
  startBridge();
  ASSERT_TRUE(host_->startUtterance(1, realtimeNs()));
  for (std::uint32_t s = 1; s <= 3; ++s) send(frame(1, s));
  // The host stays alive but its sampler stalls: the reader's deadline fires.
  ASSERT_TRUE(waitUntil([&] { return loop_.countCommands(CommandKind::kStreamTimeout) == 1; }));
  EXPECT_GE(get(counters().deadline_missed), 1u);
  EXPECT_EQ(get(counters().stream_timeouts), 1u);
  EXPECT_EQ(loop_.commands().back().utterance_id, 1u);
  // The supervisor path: the RT loop stops, the host sees it.
  std::optional<coverbal_msgs_ControllerStatus> st;
  ASSERT_TRUE(waitUntil([&] {
    if (auto s = host_->takeStatus()) st = s;
    return st && st->supervisor_state == coverbal_msgs_SUPERVISOR_STOPPING &&
           st->deadline_missed >= 1;
  }));
  // Late frames of the timed-out utterance are refused; a new START is accepted.
  send(frame(1, 4));
  ASSERT_TRUE(waitUntil([&] {
    return get(counters()
                   .rejected_by_reason[static_cast<std::size_t>(RejectReason::kNotRunning)]) == 1;
  }));
  ASSERT_TRUE(host_->startUtterance(2, realtimeNs()));
  send(frame(2, 1));
  ASSERT_TRUE(waitUntil([&] { return loop_.frames().size() == 4; }));
  EXPECT_EQ(loop_.frames().back().utterance_id, 2u);
}

TEST_F(BridgeTest, SilenceAfterEndIsNoTimeout) {
  settings_.timing.frame_deadline_ns = 200'000'000;
  startBridge();
  ASSERT_TRUE(host_->startUtterance(1, realtimeNs()));
  for (std::uint32_t s = 1; s <= 3; ++s) send(frame(1, s));
  ASSERT_TRUE(host_->endUtterance(1));
  ASSERT_TRUE(waitUntil([&] { return loop_.countCommands(CommandKind::kEnd) == 1; }));
  // Several deadlines and watchdog periods of silence.
  ASSERT_TRUE(waitUntil([&] { return get(counters().deadline_missed) >= 3; }));
  std::this_thread::sleep_for(std::chrono::milliseconds(800));  // > watchdog (3 deadlines)
  EXPECT_EQ(loop_.countCommands(CommandKind::kStreamTimeout), 0);
  EXPECT_EQ(get(counters().stream_timeouts), 0u);
}

TEST_F(BridgeTest, StartWithoutAnyFrameTimesOutByWatchdog) {
  settings_.timing.frame_deadline_ns = 50'000'000;
  startBridge();
  ASSERT_TRUE(host_->startUtterance(1, realtimeNs()));
  ASSERT_TRUE(waitUntil([&] { return loop_.countCommands(CommandKind::kStreamTimeout) == 1; }));
}

TEST_F(BridgeTest, HostGoneMidUtteranceStopsAndANewHostIsAccepted) {
  settings_.timing.frame_deadline_ns = 100'000'000;
  startBridge();
  ASSERT_TRUE(host_->startUtterance(1, realtimeNs()));
  for (std::uint32_t s = 1; s <= 3; ++s) send(frame(1, s));
  host_.reset();  // the host's participant disappears mid-utterance
  ASSERT_TRUE(waitUntil([&] { return loop_.countCommands(CommandKind::kStreamTimeout) == 1; }));
  // A restarted host reuses the same utterance id.
  host_ = std::make_unique<host::HostLink>(settings_);
  ASSERT_TRUE(host_->waitForTarget(10'000'000'000));
  ASSERT_TRUE(host_->startUtterance(1, realtimeNs()));
  for (std::uint32_t s = 1; s <= 3; ++s) send(frame(1, s));
  ASSERT_TRUE(host_->endUtterance(1));
  ASSERT_TRUE(waitUntil([&] { return loop_.frames().size() == 6; }));
  EXPECT_EQ(loop_.countCommands(CommandKind::kStart), 2);
  EXPECT_EQ(get(counters().stream_timeouts), 1u);
}

// The previous stream's silence makes the frame reader miss its deadline; a miss that the
// reader reads in the same pass as the next utterance's first frame happened before that frame
// and must not end the new utterance. The fake RT loop holds the reader up on START, so that the
// miss and the first frame are both pending when it comes back (this lost ~1 in 20 requests of
// tests/bench/dds/first_frame_bench before the fix).
TEST_F(BridgeTest, DeadlineMissBeforeTheFirstFrameDoesNotEndTheNewUtterance) {
  settings_.timing.frame_deadline_ns = 300'000'000;
  startBridge();
  ASSERT_TRUE(host_->startUtterance(1, realtimeNs()));
  for (std::uint32_t s = 1; s <= 3; ++s) send(frame(1, s));
  ASSERT_TRUE(waitUntil([&] { return loop_.frames().size() == 3; }));
  // Utterance 2 right away; its START holds the reader up 700 ms, during which the deadline of
  // utterance 1's last frame passes (300 ms) and utterance 2's stream begins (450 ms on: frames
  // 40 ms apart, so at most 7 wait in the reader's 8-deep history when it comes back, and the
  // new stream itself never misses its deadline).
  loop_.delayStarts(std::chrono::milliseconds(700));
  const auto t_start = std::chrono::steady_clock::now();
  ASSERT_TRUE(host_->startUtterance(2, realtimeNs()));
  std::this_thread::sleep_until(t_start + std::chrono::milliseconds(450));
  for (std::uint32_t s = 1; s <= 15; ++s) {
    ASSERT_TRUE(host_->publishFrame(frame(2, s)));
    std::this_thread::sleep_for(std::chrono::milliseconds(40));
  }
  ASSERT_TRUE(host_->endUtterance(2));
  ASSERT_TRUE(waitUntil([&] { return loop_.countCommands(CommandKind::kEnd) == 1; }));
  EXPECT_GE(get(counters().deadline_missed), 1u) << "the old stream's deadline was missed";
  EXPECT_EQ(loop_.countCommands(CommandKind::kStreamTimeout), 0);
  EXPECT_EQ(get(counters().stream_timeouts), 0u);
  ASSERT_FALSE(loop_.frames().empty());
  EXPECT_EQ(loop_.frames().back().utterance_id, 2u);
  EXPECT_EQ(loop_.frames().back().sequence, 15u);
}

}  // namespace
}  // namespace coverbal::target
