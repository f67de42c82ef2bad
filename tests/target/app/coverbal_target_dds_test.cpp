// coverbal-target as a process, with emulated drives on virtual CAN (the same CiA 402 master code
// as on the robot): a host (HostLink here, dds_peer) sees its status and joint states over DDS and
// drives an utterance through it; SIGTERM and SIGINT (also mid-utterance) stop it safely, exit 0.
#include <gtest/gtest.h>

#include <memory>
#include <thread>

#include "host/dds/host_link.hpp"
#include "tests/support/dds_test_support.hpp"
#include "tests/support/process.hpp"
#include "tests/support/wait_until.hpp"

namespace coverbal::target {
namespace {

using testing::ChildProcess;
using testing::field;

class CoverbalTargetDds : public ::testing::Test {
 protected:
  void SetUp() override {
    settings_ = testing::uniqueDdsSettings();
    testing::tolerantTiming(&settings_);
    env_ = testing::peerEnvironment(settings_);
  }
  // Started with its defaults (SCHED_FIFO and mlockall where permitted) but emulated drives.
  std::unique_ptr<ChildProcess> startTarget(const char* mode = "--virtual-can") {
    auto c =
        std::make_unique<ChildProcess>(std::vector<std::string>{COVERBAL_TARGET_BIN, mode}, env_);
    EXPECT_TRUE(c->started());
    EXPECT_TRUE(c->waitForOutput("drives enabled, running")) << c->out();
    return c;
  }
  msgs::DdsSettings settings_;
  std::map<std::string, std::string> env_;
};

TEST_F(CoverbalTargetDds, HostSeesStatusDrivesAnUtteranceThenSigtermStopsCleanly) {
  auto target = startTarget();
  host::HostLink link(settings_);
  ASSERT_TRUE(link.waitForTarget(30'000'000'000));
  // Its status: drives enabled, the loop ticking, holding or idle (IDLE on the wire).
  std::uint64_t first_ticks = 0;
  ASSERT_TRUE(testing::waitUntil(
      [&] {
        auto st = link.takeStatus();
        if (!st || st->supervisor_state != coverbal_msgs_SUPERVISOR_IDLE) return false;
        if (first_ticks == 0) first_ticks = st->rt_ticks;
        return st->rt_ticks > first_ticks + 100;
      },
      std::chrono::seconds(30)))
      << target->out();
  // Its joint states: the 14 joints of the reference robot, by name.
  ASSERT_TRUE(link.waitForJointState(10'000'000'000));
  const auto js = link.takeJointState();
  ASSERT_TRUE(js.has_value());
  ASSERT_EQ(js->name.size(), 14u);
  EXPECT_EQ(js->position_rad.size(), 14u);

  // A host drives a reach through it: TRACKING, then IDLE again, seen over DDS.
  const auto r =
      testing::runProcess({COVERBAL_DDS_PEER, "reach", "41"}, env_, std::chrono::seconds(90));
  ASSERT_EQ(r.exit_code, 0) << r.out << target->out();
  EXPECT_EQ(field(r.out, "saw_tracking"), 1) << r.out;
  EXPECT_GE(field(r.out, "status_frames_accepted"), 39) << r.out;

  target->signal(SIGTERM);
  const auto done = target->wait(std::chrono::seconds(60));
  EXPECT_EQ(done.exit_code, 0) << done.out;
  EXPECT_NE(done.out.find("SIGTERM: stopping"), std::string::npos) << done.out;
  EXPECT_NE(done.out.find("arms held, drives quick-stopped"), std::string::npos) << done.out;
  EXPECT_NE(done.out.find("state tracking (utterance 41"), std::string::npos) << done.out;
}

TEST_F(CoverbalTargetDds, SigintMidUtteranceDeceleratesHoldsAndStopsTheDrives) {
  auto target = startTarget();
  ChildProcess host({COVERBAL_DDS_PEER, "reach", "42"}, env_);
  ASSERT_TRUE(target->waitForOutput("state tracking (utterance 42", std::chrono::seconds(60)))
      << target->out();
  target->signal(SIGINT);
  const auto done = target->wait(std::chrono::seconds(60));
  EXPECT_EQ(done.exit_code, 0) << done.out;
  EXPECT_NE(done.out.find("SIGINT: stopping"), std::string::npos) << done.out;
  EXPECT_NE(done.out.find("arms held, drives quick-stopped"), std::string::npos) << done.out;
}

#if COVERBAL_TARGET_HAS_SIM
// --sim: the same over the Simbody plant in real time (emulated CiA 402 drives in the harness).
TEST_F(CoverbalTargetDds, SimModeIsDrivenOverDdsAndStopsOnSigterm) {
  auto target = startTarget("--sim");
  const auto r =
      testing::runProcess({COVERBAL_DDS_PEER, "reach", "43"}, env_, std::chrono::seconds(120));
  ASSERT_EQ(r.exit_code, 0) << r.out << target->out();
  EXPECT_EQ(field(r.out, "saw_tracking"), 1) << r.out;
  EXPECT_GE(field(r.out, "status_frames_accepted"), 39) << r.out;
  target->signal(SIGTERM);
  const auto done = target->wait(std::chrono::seconds(60));
  EXPECT_EQ(done.exit_code, 0) << done.out;
  EXPECT_NE(done.out.find("Simbody plant in real time"), std::string::npos) << done.out;
  EXPECT_NE(done.out.find("arms held, drives quick-stopped"), std::string::npos) << done.out;
}
#endif

}  // namespace
}  // namespace coverbal::target
