// The first-frame stamp over DDS: HostLink -> Bridge -> the real RT loop (Controller on
// IdealDrives, RtThread at 1 kHz, deadlines on CLOCK_MONOTONIC) -> rt/coverbal/status -> HostLink.
// The status the host reads back names the newest START's utterance, carries no stamp until the
// RT loop has accepted that utterance's first frame, then the CLOCK_MONOTONIC instant of the tick
// that accepted it; the next START resets it. Behaviour only: the stamp is checked to lie
// between the host's publish and its read-back (both processes' CLOCK_MONOTONIC is one clock
// here), never against a duration.
#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <optional>

#include "hal/drives/ideal_drives.hpp"
#include "host/dds/host_link.hpp"
#include "target/dds/bridge.hpp"
#include "target/rt/controller.hpp"
#include "tests/support/dds_test_support.hpp"
#include "tests/support/reach_stream.hpp"
#include "tests/support/wait_until.hpp"

namespace coverbal::target {
namespace {

std::int64_t monotonicNs() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return toNs(ts);
}
std::int64_t realtimeNs() {
  timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  return toNs(ts);
}

class Loop final : public Tickable {
 public:
  explicit Loop(Controller& c) : c_(c) {}
  void tick(std::int64_t now_ns, const TickTiming& timing) override { c_.tick(now_ns, timing); }

 private:
  Controller& c_;
};

class FirstFrameStatusTest : public ::testing::Test {
 protected:
  void SetUp() override {
    settings_ = testing::uniqueDdsSettings();
    testing::tolerantTiming(&settings_);
    drives_ = std::make_unique<hal::IdealDrives>(robot_.model, robot_.rest);
    ctl_ = std::make_unique<Controller>(robot_.model, robot_.hw, *drives_);
    loop_ = std::make_unique<Loop>(*ctl_);
    BridgeConfig bc;
    bc.dds = settings_;
    for (const auto& j : robot_.model.joints()) bc.joint_names.push_back(j.name);
    bridge_ = std::make_unique<Bridge>(bc, *ctl_);
    RtThreadConfig rc;
    rc.priority = 0;
    rc.lock_memory = false;
    rt_ = std::make_unique<RtThread>(rc, *loop_, deadline_clock_, &stamp_clock_);
    rt_->start();
    bridge_->start();
    host_ = std::make_unique<host::HostLink>(settings_);
    ASSERT_TRUE(host_->waitForTarget(30'000'000'000)) << "no target on DDS";
  }
  void TearDown() override {
    if (bridge_) bridge_->stop();
    if (rt_) rt_->stop();
  }
  // The newest status over DDS that satisfies pred (waits up to 30 s).
  template <typename Pred>
  std::optional<coverbal_msgs_ControllerStatus> statusWhere(Pred pred) {
    std::optional<coverbal_msgs_ControllerStatus> found;
    testing::waitUntil(
        [&] {
          while (auto s = host_->takeStatus())
            if (pred(*s)) found = *s;
          return found.has_value();
        },
        std::chrono::seconds(30));
    return found;
  }

  testing::ReferenceRobot robot_;
  msgs::DdsSettings settings_;
  std::unique_ptr<hal::IdealDrives> drives_;
  std::unique_ptr<Controller> ctl_;
  std::unique_ptr<Loop> loop_;
  std::unique_ptr<Bridge> bridge_;
  PosixClock deadline_clock_{CLOCK_MONOTONIC};
  PosixClock stamp_clock_{CLOCK_REALTIME};
  std::unique_ptr<RtThread> rt_;
  std::unique_ptr<host::HostLink> host_;
};

TEST_F(FirstFrameStatusTest, StatusCarriesTheFirstAcceptedFrameAndStartResetsIt) {
  std::int64_t previous_stamp = 0;
  for (std::uint64_t id : {11u, 12u}) {
    SCOPED_TRACE("utterance " + std::to_string(id));
    ASSERT_TRUE(host_->startUtterance(id, realtimeNs() + 2'000'000'000));
    // START taken by the RT loop: the status names the utterance and has no stamp yet.
    const auto pending = statusWhere(
        [&](const coverbal_msgs_ControllerStatus& s) { return s.first_frame_utterance_id == id; });
    ASSERT_TRUE(pending);
    EXPECT_EQ(pending->first_frame_monotonic_ns, 0);
    EXPECT_EQ(pending->first_frame_realtime_ns, 0);

    const std::int64_t published_mono = monotonicNs();
    const std::int64_t published_real = realtimeNs();
    ASSERT_TRUE(host_->publishFrame(testing::reachFrame(robot_.model, id, 0)));
    const auto stamped = statusWhere([&](const coverbal_msgs_ControllerStatus& s) {
      return s.first_frame_utterance_id == id && s.first_frame_monotonic_ns != 0;
    });
    const std::int64_t read_mono = monotonicNs();
    ASSERT_TRUE(stamped);
    EXPECT_EQ(stamped->frames_accepted, pending->frames_accepted + 1);
    EXPECT_GE(stamped->first_frame_monotonic_ns, published_mono);
    EXPECT_LE(stamped->first_frame_monotonic_ns, read_mono);
    EXPECT_GE(stamped->first_frame_realtime_ns, published_real);
    EXPECT_GT(stamped->first_frame_monotonic_ns, previous_stamp);
    previous_stamp = stamped->first_frame_monotonic_ns;

    // More frames of the same utterance leave the stamp alone.
    ASSERT_TRUE(host_->publishFrame(testing::reachFrame(robot_.model, id, 1)));
    const auto later = statusWhere([&](const coverbal_msgs_ControllerStatus& s) {
      return s.first_frame_utterance_id == id && s.frames_accepted >= stamped->frames_accepted + 1;
    });
    ASSERT_TRUE(later);
    EXPECT_EQ(later->first_frame_monotonic_ns, stamped->first_frame_monotonic_ns);
    EXPECT_EQ(later->first_frame_realtime_ns, stamped->first_frame_realtime_ns);
    ASSERT_TRUE(host_->cancelUtterance(id));
  }
}

}  // namespace
}  // namespace coverbal::target
