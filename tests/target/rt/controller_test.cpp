#include "target/rt/controller.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <iostream>
#include <limits>
#include <memory>
#include <random>

#include "hal/drives/ideal_drives.hpp"
#include "shared/config/hardware_config.hpp"
#include "tests/support/gesture_loop.hpp"

namespace coverbal::target {
namespace {

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kT0 = 1'000'000 * kMs;  // 1000 s: a realistic, positive time base

struct Rig {
  config::HardwareConfig hw = config::loadHardwareConfig(config::referenceHardwarePath());
  model::RobotModel model = config::loadRobot(config::referenceUrdfPath(), hw);
  std::vector<double> rest = config::restPose(model, hw);
  hal::IdealDrives drives;
  Controller ctl;
  std::int64_t now = kT0;
  std::uint32_t seq = 0;

  explicit Rig(const std::vector<double>& q0 = {}, ControllerConfig cc = {})
      : drives(model, q0.empty() ? config::restPose(model, hw) : q0), ctl(model, hw, drives, cc) {}

  void tick(int n = 1) {
    for (int i = 0; i < n; ++i) {
      ctl.tick(now);
      now += kMs;
    }
  }
  void command(msgs::CommandKind k, std::uint64_t id = 1, std::int64_t epoch = 0) {
    msgs::UtteranceCommand c;
    c.kind = k;
    c.utterance_id = id;
    c.epoch_realtime_ns = epoch;
    ASSERT_TRUE(ctl.pushCommand(c));
  }
  // A reachable wrist goal for the left arm: FK of a joint pose blended from rest.
  frames::TaskFrame frame(std::uint64_t id, std::int64_t plan_ns, double s) {
    model::ArmJoints q;
    q << -0.9 * s, 0.12 + 0.3 * s, 0.2 * s, -0.35 - 0.9 * s, 0.3 * s;
    model::ArmData d;
    model::forwardKinematics(model.arm(model::Side::kLeft), q, d);
    frames::TaskFrame f;
    f.utterance_id = id;
    f.sequence = ++seq;
    f.plan_time_ns = plan_ns;
    f.arm[0].active = true;
    f.arm[0].hand = frames::HandShape::kPointing;
    f.arm[0].p_WH = d.X_WT.translation();
    f.arm[0].R_WH = Eigen::Quaterniond(d.X_WT.linear());
    f.arm[0].w_orientation_H = Eigen::Vector3d(0.05, 0.05, 0.0);
    f.gaze_active = true;
    f.p_WG = Eigen::Vector3d(1.0, 0.3 * s, 0.6);
    return f;
  }
};

// Checks every tick's command against the URDF limits.
struct LimitWatch {
  const Rig& rig;
  LimiterState prev{};
  bool have = false;
  int violations = 0;
  void operator()() {
    const LimiterState& s = rig.ctl.command();
    const double dt = rig.ctl.dt();
    if (rig.ctl.state() == SupervisorState::kStarting ||
        rig.ctl.state() == SupervisorState::kFault) {
      have = false;
      return;
    }
    if (have) {
      for (int i = 0; i < rig.model.numJoints(); ++i) {
        const auto& l = rig.model.joints()[static_cast<std::size_t>(i)].limits;
        const std::size_t k = static_cast<std::size_t>(i);
        const double v = (s.q_rad[k] - prev.q_rad[k]) / dt;
        const double a = (v - prev.v_rad_s[k]) / dt;
        if (!(s.q_rad[k] >= l.lower_rad && s.q_rad[k] <= l.upper_rad)) ++violations;
        if (!(std::abs(v) <= l.velocity_rad_s * (1 + 1e-9))) ++violations;
        if (!(std::abs(a) <= l.acceleration_rad_s2 * (1 + 1e-6))) ++violations;
      }
    }
    prev = s;
    have = true;
  }
};

TEST(Controller, StartsHoldingThenMovesSlowlyToRest) {
  std::vector<double> q0(14, 0.0);
  q0[3] = -1.0;  // l_elbow away from rest
  Rig rig(q0);
  EXPECT_EQ(rig.ctl.state(), SupervisorState::kStarting);
  rig.tick();  // first cycle: nothing commanded, drives report ok
  rig.tick();
  EXPECT_EQ(rig.ctl.state(), SupervisorState::kHolding);
  EXPECT_DOUBLE_EQ(rig.ctl.command().q_rad[3], -1.0) << "starts from the actual position";
  rig.tick(1990);
  EXPECT_EQ(rig.ctl.state(), SupervisorState::kHolding);
  EXPECT_DOUBLE_EQ(rig.ctl.command().q_rad[3], -1.0);
  rig.tick(20);
  EXPECT_EQ(rig.ctl.state(), SupervisorState::kResting);
  LimitWatch watch{rig};
  double max_speed = 0.0;
  for (int k = 0; k < 10000 && rig.ctl.state() == SupervisorState::kResting; ++k) {
    rig.tick();
    watch();
    for (int i = 0; i < 14; ++i)
      max_speed =
          std::max(max_speed, std::abs(rig.ctl.command().v_rad_s[static_cast<std::size_t>(i)]));
  }
  EXPECT_EQ(rig.ctl.state(), SupervisorState::kIdle);
  EXPECT_LE(max_speed, 0.3 + 1e-12);
  EXPECT_EQ(watch.violations, 0);
  for (int i = 0; i < 14; ++i)
    EXPECT_NEAR(rig.ctl.command().q_rad[static_cast<std::size_t>(i)],
                rig.rest[static_cast<std::size_t>(i)], 1e-9);
}

// An utterance of 20 Hz frames sent 200 ms ahead: tracked, then the stream ends (END): the arm
// holds the last pose without a timeout being counted, and rests after the delay.
TEST(Controller, TracksAnUtteranceAndEndsCleanly) {
  Rig rig;
  rig.tick(3);
  const std::int64_t epoch = rig.now + 100 * kMs;
  rig.command(msgs::CommandKind::kStart, 1, epoch);
  LimitWatch watch{rig};
  int next = 0;
  for (int k = 0; k < 4000; ++k) {
    const std::int64_t plan = rig.now - epoch;
    while (next <= 40 && next * 50 * kMs < plan + 200 * kMs) {
      const double s = 0.5 - 0.5 * std::cos(3.14159265358979 * next / 40.0);
      ASSERT_TRUE(rig.ctl.pushFrame(rig.frame(1, next * 50 * kMs, s)));
      if (++next > 40) rig.command(msgs::CommandKind::kEnd, 1);
    }
    rig.tick();
    watch();
    if (plan > 300 * kMs && plan < 2000 * kMs) {
      EXPECT_EQ(rig.ctl.state(), SupervisorState::kTracking) << plan;
    }
  }
  const ControllerStatus st = rig.ctl.status();
  EXPECT_EQ(st.counters.frames_accepted, 41u);
  EXPECT_EQ(st.counters.stream_timeouts, 0u);
  EXPECT_EQ(st.counters.ends, 1u);
  EXPECT_EQ(rig.ctl.state(), SupervisorState::kHolding);
  EXPECT_EQ(watch.violations, 0);
  // The final pose: the wrist where the last frame put it (within 2 mm), the hand pointing.
  model::ArmJoints q;
  const auto& ch = rig.model.arm(model::Side::kLeft);
  for (int i = 0; i < 5; ++i)
    q[i] = rig.ctl.command()
               .q_rad[static_cast<std::size_t>(ch.joint_index[static_cast<std::size_t>(i)])];
  model::ArmData d;
  model::forwardKinematics(ch, q, d);
  const frames::TaskFrame last = rig.frame(1, 0, 1.0);
  EXPECT_LT((d.X_WT.translation() - last.arm[0].p_WH).norm(), 2e-3);
  EXPECT_NEAR(
      rig.ctl.command().q_rad[static_cast<std::size_t>(rig.model.handJoint(model::Side::kLeft))],
      0.75, 1e-9);
}

// A hand shape change is a step the limiter slews to by design (a braked approach to the
// preset): with the arm held still it is no limited tick, though the hand's command moves.
TEST(Controller, AHandsPresetStepIsNoLimitedTick) {
  Rig rig;
  rig.tick(3);
  const std::int64_t epoch = rig.now + 100 * kMs;
  rig.command(msgs::CommandKind::kStart, 1, epoch);
  const auto hand = static_cast<std::size_t>(rig.model.handJoint(model::Side::kLeft));
  int next = 0;
  for (int k = 0; k < 1900; ++k) {  // plan time <= 1.8 s: within the stream
    const std::int64_t plan = rig.now - epoch;
    while (next <= 40 && next * 50 * kMs < plan + 200 * kMs) {
      frames::TaskFrame f = rig.frame(1, next * 50 * kMs, 0.0);  // the rest pose, held
      f.gaze_active = false;
      f.arm[0].hand = next < 10 ? frames::HandShape::kOpen : frames::HandShape::kClosed;
      ASSERT_TRUE(rig.ctl.pushFrame(f));
      ++next;
    }
    rig.tick();
  }
  ASSERT_EQ(rig.ctl.state(), SupervisorState::kTracking);
  EXPECT_NEAR(rig.ctl.command().q_rad[hand], rig.hw.hand_presets.closed_rad, 1e-9);
  EXPECT_EQ(rig.ctl.status().counters.limited_ticks, 0u);
}

TEST(Controller, StreamTimeoutDeceleratesHoldsThenRests) {
  Rig rig;
  rig.tick(3);
  const std::int64_t epoch = rig.now;
  rig.command(msgs::CommandKind::kStart, 1, epoch);
  // Frames for 0..500 ms only, moving fast enough that the stop needs braking.
  for (int i = 0; i <= 10; ++i)
    ASSERT_TRUE(rig.ctl.pushFrame(rig.frame(1, i * 50 * kMs, i / 10.0)));
  LimitWatch watch{rig};
  int k = 0;
  for (; k < 700 && rig.ctl.state() != SupervisorState::kStopping; ++k) {
    rig.tick();
    watch();
  }
  EXPECT_EQ(rig.ctl.state(), SupervisorState::kStopping);
  EXPECT_NEAR(k, 600, 2) << "500 ms of frames + 100 ms timeout";
  EXPECT_EQ(rig.ctl.status().counters.stream_timeouts, 1u);
  for (k = 0; k < 1000 && rig.ctl.state() == SupervisorState::kStopping; ++k) {
    rig.tick();
    watch();
  }
  EXPECT_EQ(rig.ctl.state(), SupervisorState::kHolding);
  rig.tick(2000);
  EXPECT_EQ(rig.ctl.state(), SupervisorState::kResting);
  for (k = 0; k < 20000 && rig.ctl.state() == SupervisorState::kResting; ++k) {
    rig.tick();
    watch();
  }
  EXPECT_EQ(rig.ctl.state(), SupervisorState::kIdle);
  EXPECT_EQ(watch.violations, 0);
  // Late frames of the timed-out utterance are refused.
  rig.ctl.pushFrame(rig.frame(1, 600 * kMs, 0.5));
  rig.tick();
  EXPECT_EQ(
      rig.ctl.status().counters.frames_rejected[static_cast<std::size_t>(FrameCheck::kNotRunning)],
      1u);
}

TEST(Controller, StopActsAtOnceAndCancelRestsWithoutDelay) {
  for (const bool cancel : {false, true}) {
    Rig rig;
    rig.tick(3);
    const std::int64_t epoch = rig.now;
    rig.command(msgs::CommandKind::kStart, 1, epoch);
    for (int i = 0; i <= 40; ++i)
      ASSERT_TRUE(rig.ctl.pushFrame(rig.frame(1, i * 50 * kMs, i / 40.0)));
    rig.tick(300);
    ASSERT_EQ(rig.ctl.state(), SupervisorState::kTracking);
    if (cancel) rig.command(msgs::CommandKind::kCancel, 2);  // another utterance: ignored
    rig.tick();
    EXPECT_EQ(rig.ctl.state(), SupervisorState::kTracking);
    rig.command(cancel ? msgs::CommandKind::kCancel : msgs::CommandKind::kStop, 1);
    rig.tick();
    EXPECT_EQ(rig.ctl.state(), SupervisorState::kStopping);
    LimitWatch watch{rig};
    int k = 0;
    for (; k < 1000 && rig.ctl.state() == SupervisorState::kStopping; ++k) {
      rig.tick();
      watch();
    }
    rig.tick();
    EXPECT_EQ(rig.ctl.state(), cancel ? SupervisorState::kResting : SupervisorState::kHolding);
    EXPECT_EQ(watch.violations, 0);
    const auto& c = rig.ctl.status().counters;
    EXPECT_EQ(cancel ? c.cancels : c.stops, 1u);
    EXPECT_EQ(c.stream_timeouts, 0u);
  }
}

TEST(Controller, DriveFaultStopsEverythingUntilAcknowledged) {
  Rig rig;
  rig.tick(3);
  rig.command(msgs::CommandKind::kStart, 1, rig.now);
  for (int i = 0; i <= 40; ++i)
    ASSERT_TRUE(rig.ctl.pushFrame(rig.frame(1, i * 50 * kMs, i / 40.0)));
  rig.tick(300);
  ASSERT_EQ(rig.ctl.state(), SupervisorState::kTracking);
  hal::DriveFault f;
  f.kind = hal::FaultKind::kEmergency;
  f.joint = 3;
  rig.drives.injectFault(f);
  rig.tick(2);
  EXPECT_EQ(rig.ctl.state(), SupervisorState::kFault);
  const ControllerStatus st = rig.ctl.status();
  EXPECT_EQ(st.fault.kind, hal::FaultKind::kEmergency);
  EXPECT_EQ(st.fault.joint, 3);
  EXPECT_EQ(st.counters.drive_faults, 1u);
  EXPECT_EQ(st.utterance_id, 0u) << "the utterance is dropped";
  rig.command(msgs::CommandKind::kStop);  // acknowledged, but the drives still report the fault
  rig.tick(10);
  EXPECT_EQ(rig.ctl.state(), SupervisorState::kFault);
  rig.drives.reset();
  rig.command(msgs::CommandKind::kStop);
  rig.tick(3);
  EXPECT_EQ(rig.ctl.state(), SupervisorState::kHolding);
  EXPECT_EQ(rig.ctl.command().v_rad_s[3], 0.0);
}

// 10^5 frames (issue #13) in release; under the sanitizer presets (ASan + UBSan at -O0 took
// > 11 min for 10^5 and 200 s for 10^4 at load 8; COVERBAL_SANITIZE comes from CoverbalFlags.cmake)
// 5 000, the same mix of cases.
#if defined(COVERBAL_SANITIZE)
constexpr int kHostileFrames = 5'000;
#else
constexpr int kHostileFrames = 100'000;
#endif

// kHostileFrames random and hostile frames (NaN, Inf, 1e300, jumps, reversed time, wrong
// utterances, duplicates) interleaved with commands: never a position, velocity or acceleration
// limit violation, and every frame is either accepted or counted as rejected.
TEST(Controller, HostileFramesNeverViolateLimits) {
  std::cout << "[ INFO     ] " << kHostileFrames << " hostile frames\n";
  RecordProperty("hostile_frames", kHostileFrames);
  Rig rig;
  rig.tick(3);
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> kind(0, 15);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  LimitWatch watch{rig};
  std::uint64_t utterance = 1;
  std::int64_t epoch = rig.now;
  rig.command(msgs::CommandKind::kStart, utterance, epoch);
  std::int64_t plan_next = 0;
  std::uint64_t pushed = 0;
  for (int f = 0; f < kHostileFrames; ++f) {
    frames::TaskFrame fr = rig.frame(utterance, plan_next, 0.5 + 0.5 * u(rng));
    plan_next += 5 * kMs;
    switch (kind(rng)) {
      case 0:
        fr.arm[0].p_WH.x() = nan;
        break;
      case 1:
        fr.arm[1].p_WH.z() = inf;
        fr.arm[1].active = true;
        break;
      case 2:
        fr.arm[0].p_WH *= 1e300;
        break;
      case 3:
        fr.arm[0].p_WH += Eigen::Vector3d(u(rng), u(rng), u(rng)) * 2.0;
        break;  // jump
      case 4:
        fr.plan_time_ns -= 500 * kMs;
        break;  // reversed time
      case 5:
        fr.sequence -= 3;
        break;  // out of order
      case 6:
        fr.utterance_id += 1;
        break;  // another utterance
      case 7:
        fr.arm[0].R_WH.coeffs() = Eigen::Vector4d(u(rng), u(rng), u(rng), u(rng)) * 5;
        break;
      case 8:
        fr.arm[1] = fr.arm[0];
        fr.arm[1].p_WH.y() = -fr.arm[1].p_WH.y() + 0.3 * u(rng);
        break;  // both arms, crossing
      case 9:
        fr.arm[0].p_WH = Eigen::Vector3d(0.0, 0.0, 0.25);
        break;  // inside the torso
      case 10:
        fr.p_WG = Eigen::Vector3d(-2.0, u(rng), u(rng));
        break;  // gaze behind
      case 11:
        fr.arm[0].w_position = 1e6;
        break;
      default:
        break;
    }
    if (rig.ctl.pushFrame(fr)) ++pushed;
    // Ticks between frames: 1-9 (frames 5 ms apart), sometimes long gaps (stream timeouts).
    const int gap = f % 997 == 0 ? 300 : 1 + f % 9;
    for (int t = 0; t < gap; ++t) {
      rig.tick();
      watch();
      plan_next = std::max(plan_next, rig.now - epoch);
    }
    if (f % 5003 == 0) rig.command(msgs::CommandKind::kStop);
    if (f % 2999 == 0 || rig.ctl.status().utterance_id == 0) {
      ++utterance;
      epoch = rig.now;
      plan_next = 0;
      rig.command(msgs::CommandKind::kStart, utterance, epoch);
    }
  }
  rig.tick(5);
  EXPECT_EQ(watch.violations, 0);
  const ControllerCounters c = rig.ctl.status().counters;
  std::uint64_t rejected = 0;
  for (auto r : c.frames_rejected) rejected += r;
  EXPECT_EQ(c.frames_accepted + rejected, pushed);
  // Every kind of case occurred often (bounds scale with the frame count: at 10^5 frames
  // > 10 000 accepted, > 1 000 of each rejection kind, > 100 jumps, > 10 stream timeouts).
  const std::uint64_t n = static_cast<std::uint64_t>(kHostileFrames);
  EXPECT_GT(c.frames_accepted, n / 10);
  EXPECT_GT(c.frames_rejected[static_cast<std::size_t>(FrameCheck::kNonFinite)], n / 100);
  EXPECT_GT(c.frames_rejected[static_cast<std::size_t>(FrameCheck::kAbsurd)], n / 100);
  EXPECT_GT(c.frames_rejected[static_cast<std::size_t>(FrameCheck::kOutOfOrder)], n / 100);
  EXPECT_GT(c.frames_rejected[static_cast<std::size_t>(FrameCheck::kJump)], n / 1000);
  EXPECT_GT(c.stream_timeouts, n / 10000);
  std::cout << "[ INFO     ] accepted " << c.frames_accepted << ", non-finite "
            << c.frames_rejected[static_cast<std::size_t>(FrameCheck::kNonFinite)] << ", absurd "
            << c.frames_rejected[static_cast<std::size_t>(FrameCheck::kAbsurd)] << ", out of order "
            << c.frames_rejected[static_cast<std::size_t>(FrameCheck::kOutOfOrder)] << ", jump "
            << c.frames_rejected[static_cast<std::size_t>(FrameCheck::kJump)]
            << ", stream timeouts " << c.stream_timeouts << "\n";
  EXPECT_EQ(c.ik_invalid, 0u);
}

// The tracking configuration (trackingIkConfig: orientation rows scaled by 0.02) keeps the IK
// on its fast path (one LDL^T solve) at ordinary postures: both arms on slow loops in front of
// the body with the weights the motor planner sends (pointing: 1, 1, 0.1 on the hand axes; other
// shapes 0.1, 1, 1). The decomposition path is for singular configurations only.
TEST(Controller, TrackingConfigurationTakesTheFastIkPath) {
  Rig rig;
  rig.tick(3);
  const std::int64_t epoch = rig.now + 100 * kMs;
  rig.command(msgs::CommandKind::kStart, 1, epoch);
  const auto streamFrame = [&](int k) {
    frames::TaskFrame f = rig.frame(1, k * 50 * kMs, 0.0);
    testing::setGestureLoopArms(f, k);
    return f;
  };
  const ik::IkData& ikd = rig.ctl.ikData();
  std::array<std::uint64_t, 2> fast0{}, decomposition0{};
  int next = 0;
  constexpr int kApproachTicks = 1000;  // from the rest pose (arms down) onto the loops
  constexpr int kTrackTicks = 3000;
  for (int t = 0; t < kApproachTicks + kTrackTicks; ++t) {
    const std::int64_t plan = rig.now - epoch;
    while (next * 50 * kMs < plan + 200 * kMs) ASSERT_TRUE(rig.ctl.pushFrame(streamFrame(next++)));
    if (t == kApproachTicks) {
      fast0 = ikd.fast_solves;
      decomposition0 = ikd.decomposition_solves;
    }
    rig.tick();
  }
  ASSERT_EQ(rig.ctl.state(), SupervisorState::kTracking);
  EXPECT_EQ(rig.ctl.status().counters.stream_timeouts, 0u);
  for (std::size_t a = 0; a < 2; ++a) {
    const std::uint64_t fast = ikd.fast_solves[a] - fast0[a];
    const std::uint64_t decomposition = ikd.decomposition_solves[a] - decomposition0[a];
    std::cout << "[ INFO     ] arm " << a << ": " << fast << " fast / " << decomposition
              << " decomposition solves in " << kTrackTicks
              << " tracking ticks (approach: " << fast0[a] << " / " << decomposition0[a] << ")\n";
    EXPECT_EQ(fast + decomposition, static_cast<std::uint64_t>(kTrackTicks)) << a;
    EXPECT_EQ(decomposition, 0u) << a;
  }
}

// Same inputs, same outputs, bit for bit.
TEST(Controller, DeterministicRuns) {
  auto run = [](std::vector<double>& trace) {
    Rig rig;
    rig.tick(3);
    rig.command(msgs::CommandKind::kStart, 1, rig.now);
    for (int i = 0; i <= 30; ++i)
      rig.ctl.pushFrame(rig.frame(1, i * 50 * kMs, std::sin(i * 0.2) * 0.5 + 0.5));
    for (int k = 0; k < 2500; ++k) {
      rig.tick();
      for (int j = 0; j < 14; ++j)
        trace.push_back(rig.ctl.command().q_rad[static_cast<std::size_t>(j)]);
    }
  };
  std::vector<double> a, b;
  run(a);
  run(b);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(double)), 0);
}

TEST(Controller, PollStateReportsFreshSnapshots) {
  Rig rig;
  RtState s;
  rig.tick(3);
  EXPECT_TRUE(rig.ctl.pollState(&s));
  EXPECT_FALSE(rig.ctl.pollState(&s));
  EXPECT_EQ(s.num_joints, 14);
  EXPECT_EQ(s.rt_ticks, 3u);
  EXPECT_EQ(s.supervisor_state, toWire(SupervisorState::kHolding));
  rig.tick();
  EXPECT_TRUE(rig.ctl.pollState(&s));
  EXPECT_EQ(s.stamp_realtime_ns, rig.now - kMs);
}

TEST(Controller, RejectsBadConfiguration) {
  const config::HardwareConfig hw = config::loadHardwareConfig(config::referenceHardwarePath());
  const model::RobotModel m = config::loadRobot(config::referenceUrdfPath(), hw);
  hal::IdealDrives drives(m);
  ControllerConfig c;
  c.rate_hz = 0;
  EXPECT_THROW(Controller(m, hw, drives, c), std::invalid_argument);
  ControllerConfig c2;
  c2.ik.position_margin_rad = 0.0;
  EXPECT_THROW(Controller(m, hw, drives, c2), std::invalid_argument);
}

}  // namespace
}  // namespace coverbal::target
