// End to end on the robot-PC side: a host process (dds_peer reach, HostLink) publishes an
// utterance's frames and START/END over the loopback profile; here the target runs the DDS
// Bridge in front of the real RT loop (target::Controller over hal::IdealDrives, ticked by an
// RtThread at 1 kHz). Checks what the controller did tick by tick (recorded on the RT thread into
// preallocated storage) and what the host saw over DDS.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <memory>
#include <thread>

#include "hal/drives/ideal_drives.hpp"
#include "target/dds/bridge.hpp"
#include "target/rt/controller.hpp"
#include "tests/support/dds_test_support.hpp"
#include "tests/support/process.hpp"
#include "tests/support/reach_stream.hpp"
#include "tests/support/wait_until.hpp"

namespace coverbal::target {
namespace {

using testing::field;
using testing::runProcess;

struct TickSample {
  std::int64_t plan_ns = 0;
  SupervisorState state = SupervisorState::kStarting;
  model::ArmJoints q_left = model::ArmJoints::Zero();  // commanded, rad
};

// Ticks the controller and records every tick into storage reserved up front (the RT thread
// never allocates). Read the samples after the RtThread has stopped.
class RecordingLoop final : public Tickable {
 public:
  RecordingLoop(Controller& ctl, const model::RobotModel& model) : ctl_(ctl), model_(model) {
    samples_.resize(120'000);  // 2 minutes at 1 kHz
  }
  void tick(std::int64_t now_ns, const TickTiming& timing) override {
    ctl_.tick(now_ns, timing);
    if (n_ >= samples_.size()) return;
    TickSample& s = samples_[n_];
    s.plan_ns = ctl_.status().plan_time_ns;
    s.state = ctl_.state();
    const model::ArmChain& ch = model_.arm(model::Side::kLeft);
    for (int i = 0; i < model::kArmDof; ++i)
      s.q_left[i] =
          ctl_.command()
              .q_rad[static_cast<std::size_t>(ch.joint_index[static_cast<std::size_t>(i)])];
    ++n_;
  }
  std::vector<TickSample> samples() const {
    return {samples_.begin(), samples_.begin() + static_cast<std::ptrdiff_t>(n_)};
  }

 private:
  Controller& ctl_;
  const model::RobotModel& model_;
  std::vector<TickSample> samples_;
  std::size_t n_ = 0;
};

// Index of the first sample at or after `from` in state s, or -1.
int firstIn(const std::vector<TickSample>& v, SupervisorState s, int from = 0) {
  for (int i = std::max(from, 0); i < static_cast<int>(v.size()); ++i)
    if (v[static_cast<std::size_t>(i)].state == s) return i;
  return -1;
}

Eigen::Vector3d leftWrist(const model::RobotModel& m, const model::ArmJoints& q) {
  model::ArmData d;
  model::forwardKinematics(m.arm(model::Side::kLeft), q, d);
  return d.X_WT.translation();
}

class ControllerBridgeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    settings_ = testing::uniqueDdsSettings();
    testing::tolerantTiming(&settings_);
    drives_ = std::make_unique<hal::IdealDrives>(robot_.model, robot_.rest);
    ControllerConfig cc;
    cc.rest_delay_ns = 300'000'000;
    ctl_ = std::make_unique<Controller>(robot_.model, robot_.hw, *drives_, cc);
    loop_ = std::make_unique<RecordingLoop>(*ctl_, robot_.model);
    BridgeConfig bc;
    bc.dds = settings_;
    for (const auto& j : robot_.model.joints()) bc.joint_names.push_back(j.name);
    bridge_ = std::make_unique<Bridge>(bc, *ctl_);
    // SCHED_FIFO where permitted, as on the robot (a few us per 1 ms tick); no mlockall in a
    // test. Where refused the loop runs under the normal scheduler and may miss ticks on a
    // loaded machine; the checks that need the loop's rate say so (loopKeptItsRate).
    RtThreadConfig rc;
    rc.priority = 50;
    rc.lock_memory = false;
    rt_ = std::make_unique<RtThread>(rc, *loop_, deadline_clock_, &stamp_clock_);
    rt_->start();
    bridge_->start();
    env_ = testing::peerEnvironment(settings_);
    for (int k = 0; k < testing::kReachFrames; ++k)
      frames_.push_back(testing::reachFrame(robot_.model, 0, k));
  }
  void TearDown() override { stopTarget(); }
  void stopTarget() {
    if (bridge_) bridge_->stop();
    if (rt_) rt_->stop();
  }
  // The controller integrates with dt = 1 / rate per tick, so a tick the RT thread misses (an
  // overrun: the normal scheduler on a loaded machine) is motion the command lags behind by.
  // Tracking accuracy is only judged when at most 5 % of the ticks were missed.
  bool loopKeptItsRate() const {
    const std::uint64_t ticks = rt_->ticks(), overruns = rt_->overruns();
    if (overruns * 20 <= ticks) return true;
    std::printf("the RT loop missed %llu of %llu ticks (%s): tracking accuracy not judged\n",
                static_cast<unsigned long long>(overruns),
                static_cast<unsigned long long>(ticks + overruns),
                rt_->realtimeScheduling() ? "SCHED_FIFO" : "SCHED_FIFO refused");
    return false;
  }
  bool waitForState(SupervisorState s, int seconds = 30) {
    return testing::waitUntil([&] { return ctl_->status().state == s; },
                              std::chrono::seconds(seconds));
  }

  testing::ReferenceRobot robot_;
  msgs::DdsSettings settings_;
  std::unique_ptr<hal::IdealDrives> drives_;
  std::unique_ptr<Controller> ctl_;
  std::unique_ptr<RecordingLoop> loop_;
  std::unique_ptr<Bridge> bridge_;
  PosixClock deadline_clock_{CLOCK_MONOTONIC};
  PosixClock stamp_clock_{CLOCK_REALTIME};
  std::unique_ptr<RtThread> rt_;
  std::map<std::string, std::string> env_;
  std::vector<frames::TaskFrame> frames_;
};

TEST_F(ControllerBridgeTest, HostStreamIsTrackedReportedOverDdsThenTheArmRests) {
  ASSERT_TRUE(waitForState(SupervisorState::kIdle)) << "drives at rest: the loop starts idle";
  const auto r = runProcess({COVERBAL_DDS_PEER, "reach", "21"}, env_, std::chrono::seconds(90));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(field(r.out, "acked"), 1) << r.out;
  EXPECT_EQ(field(r.out, "saw_tracking"), 1) << r.out;  // over DDS, from the real controller
  EXPECT_EQ(field(r.out, "idle_after_tracking"), 1) << r.out;
  // Best effort on loopback: a lost datagram is allowed, a rejected frame is not.
  EXPECT_GE(field(r.out, "status_frames_accepted"), testing::kReachFrames - 2) << r.out;
  ASSERT_TRUE(waitForState(SupervisorState::kIdle)) << "back at the rest pose";
  stopTarget();

  const ControllerStatus st = ctl_->status();
  EXPECT_GE(st.counters.frames_accepted, static_cast<std::uint64_t>(testing::kReachFrames - 2));
  for (std::uint64_t n : st.counters.frames_rejected) EXPECT_EQ(n, 0u);
  EXPECT_EQ(st.counters.starts, 1u);
  EXPECT_EQ(st.counters.ends, 1u);
  EXPECT_EQ(st.counters.stream_timeouts, 0u);
  EXPECT_EQ(bridge_->counters().frames_rejected.load(), 0u);
  EXPECT_EQ(bridge_->counters().stream_timeouts.load(), 0u);
  EXPECT_GT(bridge_->counters().states_published.load(), 0u);

  // The supervisor's path: tracking, (stopping,) holding after END, resting, idle at rest.
  const std::vector<TickSample> v = loop_->samples();
  const int tracking = firstIn(v, SupervisorState::kTracking);
  ASSERT_GE(tracking, 0);
  // After END the reach has already come to rest (the stream eases out), so STOPPING may last
  // no tick at all.
  int stopping = tracking;
  while (stopping < static_cast<int>(v.size()) &&
         v[static_cast<std::size_t>(stopping)].state == SupervisorState::kTracking)
    ++stopping;
  ASSERT_LT(stopping, static_cast<int>(v.size()));
  const SupervisorState after = v[static_cast<std::size_t>(stopping)].state;
  ASSERT_TRUE(after == SupervisorState::kStopping || after == SupervisorState::kHolding)
      << toString(after);
  const int holding = firstIn(v, SupervisorState::kHolding, stopping);
  ASSERT_GE(holding, stopping);
  const int resting = firstIn(v, SupervisorState::kResting, holding);
  ASSERT_GT(resting, holding);
  ASSERT_GT(firstIn(v, SupervisorState::kIdle, resting), resting);

  // While tracking (after a short settling), the commanded joints put the wrist where the
  // frames ask for at that plan time.
  // A tick that came late (the loop preempted on a loaded machine: its plan time jumps by more
  // than a period) leaves the IK, which steps one period per tick within the joints' speed
  // limits, behind the reference for a while: the 100 ms after one are not judged.
  double max_err_m = 0.0, max_move_rad = 0.0;
  int tracked = 0, after_late = 0;
  std::int64_t late_until_ns = -1;
  for (int i = tracking; i < stopping; ++i) {
    const TickSample& s = v[static_cast<std::size_t>(i)];
    ASSERT_EQ(s.state, SupervisorState::kTracking) << "tick " << i;
    const model::ArmJoints q_rest = testing::reachArmJoints(0.0);
    max_move_rad = std::max(max_move_rad, (s.q_left - q_rest).cwiseAbs().maxCoeff());
    if (i > tracking && s.plan_ns - v[static_cast<std::size_t>(i - 1)].plan_ns > 1'500'000)
      late_until_ns = s.plan_ns + 100'000'000;
    if (s.plan_ns < late_until_ns) {
      ++after_late;
      continue;
    }
    if (s.plan_ns < 200'000'000) continue;
    const double err =
        (leftWrist(robot_.model, s.q_left) - testing::reachWristAt(frames_, s.plan_ns)).norm();
    max_err_m = std::max(max_err_m, err);
    ++tracked;
  }
  std::printf(
      "tracked %d ticks, max wrist error %.2f mm, overruns %llu, %d ticks after a late one "
      "not judged\n",
      tracked, max_err_m * 1e3, static_cast<unsigned long long>(rt_->overruns()), after_late);
  EXPECT_GT(max_move_rad, 0.5) << "the arm moved";
  if (loopKeptItsRate()) {
    // ~1 800 ticks between 0.2 s and the end of the stream; on a loaded VM a third of them or more
    // can follow a late tick.
    EXPECT_GT(tracked, 250) << "ticks judged between 0.2 s and the end of the stream";
    EXPECT_LT(max_err_m, 0.01) << "wrist tracking error over DDS + RT loop";
    // Where it held (at the end of the hold, once a loop that was behind has caught up): where
    // the last frame put the wrist.
    const Eigen::Vector3d held =
        leftWrist(robot_.model, v[static_cast<std::size_t>(resting - 1)].q_left);
    EXPECT_LT((held - frames_.back().arm[0].p_WH).norm(), 3e-3);
  }
}

TEST_F(ControllerBridgeTest, HostKilledMidStreamStopsTheArmThenANewHostIsAccepted) {
  ASSERT_TRUE(waitForState(SupervisorState::kIdle));
  const auto crashed =
      runProcess({COVERBAL_DDS_PEER, "reach", "22", "15"}, env_, std::chrono::seconds(90));
  ASSERT_EQ(crashed.term_signal, SIGKILL) << crashed.out;
  EXPECT_EQ(field(crashed.out, "acked"), 1) << crashed.out;
  // The stream runs dry: stream timeout, the arm decelerates and holds.
  ASSERT_TRUE(testing::waitUntil(
      [&] {
        const ControllerStatus s = ctl_->status();
        return s.counters.stream_timeouts >= 1 &&
               (s.state == SupervisorState::kHolding || s.state == SupervisorState::kResting ||
                s.state == SupervisorState::kIdle);
      },
      std::chrono::seconds(30)));
  // A restarted host is accepted and tracked to the end.
  const auto r = runProcess({COVERBAL_DDS_PEER, "reach", "23"}, env_, std::chrono::seconds(90));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(field(r.out, "saw_tracking"), 1) << r.out;
  stopTarget();

  const std::vector<TickSample> v = loop_->samples();
  const int tracking = firstIn(v, SupervisorState::kTracking);
  ASSERT_GE(tracking, 0);
  const int stopping = firstIn(v, SupervisorState::kStopping, tracking);
  ASSERT_GT(stopping, tracking);
  ASSERT_GT(firstIn(v, SupervisorState::kHolding, stopping), stopping);
  // It stopped short of the stream's end: the crash cut it off mid-reach.
  const Eigen::Vector3d at_stop =
      leftWrist(robot_.model, v[static_cast<std::size_t>(stopping)].q_left);
  EXPECT_GT((at_stop - frames_.back().arm[0].p_WH).norm(), 0.02);
  const ControllerStatus st = ctl_->status();
  EXPECT_EQ(st.counters.starts, 2u);
  EXPECT_GE(st.counters.stream_timeouts, 1u);
  EXPECT_GE(firstIn(v, SupervisorState::kTracking, stopping), stopping) << "second host tracked";
}

}  // namespace
}  // namespace coverbal::target
