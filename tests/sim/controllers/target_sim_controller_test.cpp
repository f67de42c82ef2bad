// The target's real controller (target::Controller) in the sim loop: controller -> Cia402Drives
// -> virtual CAN -> HAL drive emulators -> servos -> Simbody plant, the trace on disk.
#include "sim/controllers/target_sim_controller.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "tests/sim/sim_trace_util.hpp"

namespace coverbal::sim {
namespace {

using namespace coverbal::sim::testing;
using target::SupervisorState;

struct TargetRun {
  explicit TargetRun(const SimSetup& setup = referenceSetup())
      : harness(setup),
        controller(harness.model(), harness.hardware(), harness.drives(), options.epoch_s) {}
  // frames_s: plan-time length of the reference (default: the whole run).
  SimRunResult go(ReferenceMotion::Kind kind, double duration_s, const std::string& trace = "",
                  double frames_s = -1.0) {
    motion = motionFor(harness, kind);
    auto frames = makeReferenceSource(motion, 50.0, frames_s < 0.0 ? duration_s : frames_s);
    options.duration_s = duration_s;
    options.trace_path = trace;
    return harness.run(controller, *frames, options);
  }
  SimRunOptions options;
  SimHarness harness;
  TargetSimController controller;
  ReferenceMotion motion;
};

// Wrist position error |ref - act| of one side per row (m), NaN where no reference was held.
std::vector<double> wristError(const std::map<std::string, std::vector<std::string>>& cols,
                               const char* side) {
  const std::string s(side);
  const auto valid = numbers(cols.at("ref_valid"));
  std::vector<double> e(valid.size(), std::nan(""));
  std::array<std::vector<double>, 3> ref, act;
  for (int i = 0; i < 3; ++i) {
    const std::string axis(1, "xyz"[i]);
    ref[static_cast<std::size_t>(i)] = numbers(cols.at("ref_" + s + "_p" + axis));
    act[static_cast<std::size_t>(i)] = numbers(cols.at("act_" + s + "_wrist_p" + axis));
  }
  for (std::size_t k = 0; k < e.size(); ++k) {
    if (valid[k] == 0.0) continue;
    double sq = 0.0;
    for (std::size_t i = 0; i < 3; ++i) sq += std::pow(ref[i][k] - act[i][k], 2);
    e[k] = std::sqrt(sq);
  }
  return e;
}

double maxOver(const std::vector<double>& v, std::size_t from, std::size_t to) {
  double m = 0.0;
  for (std::size_t k = from; k < to && k < v.size(); ++k) m = std::max(m, v[k]);
  return m;
}

void expectNoRejectedFrames(const target::ControllerCounters& c) {
  for (std::size_t i = 1; i < c.frames_rejected.size(); ++i)
    EXPECT_EQ(c.frames_rejected[i], 0u) << target::toString(static_cast<target::FrameCheck>(i));
  EXPECT_EQ(c.frames_dropped_queue_full, 0u);
  EXPECT_GT(c.frames_accepted, 0u);
}

// Every commanded and every actual joint position inside the URDF limits, every row.
void expectWithinLimits(const SimHarness& h,
                        const std::map<std::string, std::vector<std::string>>& cols) {
  for (const auto& j : h.model().joints()) {
    for (const char* kind : {"cmd_", "act_"}) {
      const auto q = numbers(cols.at(kind + j.name));
      int outside = 0;
      for (double v : q)
        if (!std::isnan(v) && !(v >= j.limits.lower_rad && v <= j.limits.upper_rad)) ++outside;
      EXPECT_EQ(outside, 0) << kind << j.name;
    }
  }
}

TEST(TargetSimController, RejectsAStartTheControllerWouldIgnore) {
  SimHarness h(referenceSetup(DriveBackend::kDirect));
  EXPECT_THROW(TargetSimController(h.model(), h.hardware(), h.drives(), 0.0),
               std::invalid_argument);
  EXPECT_THROW(TargetSimController(h.model(), h.hardware(), h.drives(), 0.5, 0),
               std::invalid_argument);
}

TEST(TargetSimController, TracksTheWristStepOverCia402) {
  const std::string path = tempPath("tsc_step");
  TargetRun run;
  const SimRunResult r = run.go(ReferenceMotion::Kind::kStep, 3.5, path);
  EXPECT_EQ(r.last_drive_return, hal::DriveReturn::kOk);
  EXPECT_EQ(r.max_joint_limit_excess_rad, 0.0);
  const auto& c = run.controller.controller().counters();
  expectNoRejectedFrames(c);
  EXPECT_EQ(c.drive_faults, 0u);
  EXPECT_EQ(c.stream_timeouts, 0u);
  const auto cols = readColumns(path);
  expectWithinLimits(run.harness, cols);
  const auto& state = cols.at("supervisor");
  EXPECT_EQ(state[600], "tracking");
  EXPECT_EQ(state.back(), "tracking");
  const auto er = wristError(cols, "r"), el = wristError(cols, "l");
  const std::size_t n = er.size();
  // The step moved the reference 0.21 m.
  const auto ref_x = numbers(cols.at("ref_r_px"));
  EXPECT_NEAR(ref_x[n - 1] - ref_x[600], 0.15, 1e-9);
  // The step (minimum jerk over 1.2 s from plan 0.5 s) is over at sim 2.2 s; settled over the
  // last 0.5 s. The servos' integral action removes the gravity sag a PD loop leaves (gravity
  // torque / Kp, ~7 mm at the wrist from the elbow alone): settled within 2 mm (encoder dither).
  const double settled_r = maxOver(er, n - 500, n), settled_l = maxOver(el, n - 500, n);
  // While moving (peak 0.33 m/s): the servo lag (~10 ms, see the circle) times the speed plus
  // the transient following error: well under 2 cm; 4 cm bounds it.
  const double peak_r = maxOver(er, 1000, n);
  std::printf("step: settled error r %.4f l %.4f m, peak r %.4f m\n", settled_r, settled_l, peak_r);
  RecordProperty("settled_error_r_mm", static_cast<int>(1000 * settled_r));
  RecordProperty("peak_error_r_mm", static_cast<int>(1000 * peak_r));
  EXPECT_LT(settled_r, 0.002);
  EXPECT_LT(settled_l, 0.015);
  EXPECT_LT(peak_r, 0.04);
  const auto act_x = numbers(cols.at("act_r_wrist_px")), act_z = numbers(cols.at("act_r_wrist_pz"));
  EXPECT_NEAR(act_x[n - 1], act_x[n - 500], 1e-3);
  EXPECT_NEAR(act_z[n - 1], act_z[n - 500], 1e-3);
  std::filesystem::remove(path);
}

TEST(TargetSimController, TracksTheCircleOverCia402) {
  const std::string path = tempPath("tsc_circle");
  TargetRun run;
  const SimRunResult r = run.go(ReferenceMotion::Kind::kCircle, 6.5, path);
  EXPECT_EQ(r.last_drive_return, hal::DriveReturn::kOk);
  EXPECT_EQ(r.max_joint_limit_excess_rad, 0.0);
  const auto& c = run.controller.controller().counters();
  expectNoRejectedFrames(c);
  EXPECT_EQ(c.stream_timeouts, 0u);
  const auto cols = readColumns(path);
  expectWithinLimits(run.harness, cols);
  // Steady circling: after the ease-in period (plan 2 s = tick 2500).
  const std::size_t from = 2500, n = cols.at("tick").size();
  for (const char* s : {"l", "r"}) {
    const auto e = wristError(cols, s);
    const double worst = maxOver(e, from, n);
    // Best delay aligning the actual wrist to the reference, and the error left after it.
    std::array<std::vector<double>, 3> ref, act;
    for (int i = 0; i < 3; ++i) {
      const std::string axis(1, "xyz"[i]);
      ref[static_cast<std::size_t>(i)] = numbers(cols.at("ref_" + std::string(s) + "_p" + axis));
      act[static_cast<std::size_t>(i)] =
          numbers(cols.at("act_" + std::string(s) + "_wrist_p" + axis));
    }
    int best_lag = 0;
    double best = 1e300;
    for (int lag = 0; lag < 300; ++lag) {
      double sum = 0.0;
      for (std::size_t k = from; k < n; ++k)
        for (std::size_t i = 0; i < 3; ++i)
          sum += std::pow(act[i][k] - ref[i][k - static_cast<std::size_t>(lag)], 2);
      if (sum < best) best = sum, best_lag = lag;
    }
    const double residual_rms = std::sqrt(best / static_cast<double>(n - from));
    std::printf("circle %s: worst error %.4f m, lag %d ms, residual rms %.4f m\n", s, worst,
                best_lag, residual_rms);
    // The wrist moves at 0.25 m/s; the lag (the SYNC latency, interpolation and the servos'
    // transient following error: the PID's integral action removes the steady ramp lag a PD
    // loop would keep) keeps it within 4 cm of the moving reference, and once the lag is taken
    // out within ~1 cm.
    EXPECT_LT(worst, 0.04) << s;
    EXPECT_GE(best_lag, 3) << s;
    EXPECT_LE(best_lag, 150) << s;
    EXPECT_LT(residual_rms, 0.012) << s;
  }
  std::filesystem::remove(path);
}

TEST(TargetSimController, DriveFaultEndsInFaultWithEveryDriveStopped) {
  const std::string path = tempPath("tsc_fault");
  TargetRun run;
  run.options.faults.push_back({1.5, run.harness.model().jointIndex("r_shoulder_pitch"), 0x2310});
  const SimRunResult r = run.go(ReferenceMotion::Kind::kCircle, 3.0, path);
  EXPECT_EQ(r.last_drive_return, hal::DriveReturn::kFault);
  EXPECT_EQ(r.max_joint_limit_excess_rad, 0.0);
  const target::Controller& ctl = run.controller.controller();
  EXPECT_EQ(ctl.state(), SupervisorState::kFault);
  EXPECT_EQ(ctl.counters().drive_faults, 1u);
  const target::ControllerStatus st = ctl.status();
  EXPECT_EQ(st.fault.joint, run.harness.model().jointIndex("r_shoulder_pitch"));
  // Every drive left "operation enabled": each servo holds (quick stop or fault reaction).
  for (int j = 0; j < run.harness.model().numJoints(); ++j)
    EXPECT_NE(run.harness.rig().servo(j).mode(), ServoMode::kTracking)
        << run.harness.model().joints()[static_cast<std::size_t>(j)].name;
  const auto cols = readColumns(path);
  const auto& state = cols.at("supervisor");
  EXPECT_EQ(state[1400], "tracking");
  const auto first_fault = std::find(state.begin(), state.end(), "fault") - state.begin();
  EXPECT_GE(first_fault, 1500);
  EXPECT_LE(first_fault, 1510) << "the fault reaches the supervisor within a few SYNC periods";
  EXPECT_TRUE(std::all_of(state.begin() + first_fault, state.end(),
                          [](const std::string& s) { return s == "fault"; }));
  // Nothing commanded after the fault.
  EXPECT_EQ(cols.at("cmd_r_elbow").back(), "nan");
  // The robot stopped: every joint still over the last 0.5 s, the wrist stopped within 5 cm.
  for (const auto& j : run.harness.model().joints()) {
    const auto q = numbers(cols.at("act_" + j.name));
    EXPECT_NEAR(q.back(), q[q.size() - 500], 5e-4) << j.name;
  }
  const auto x = numbers(cols.at("act_r_wrist_px")), z = numbers(cols.at("act_r_wrist_pz"));
  EXPECT_LT(std::hypot(x.back() - x[1500], z.back() - z[1500]), 0.05);
  std::filesystem::remove(path);
}

TEST(TargetSimController, TwoRunsGiveBitIdenticalTraces) {
  const std::string a = tempPath("tsc_det_a"), b = tempPath("tsc_det_b");
  TargetRun first, second;
  const SimRunResult ra = first.go(ReferenceMotion::Kind::kCircle, 2.0, a);
  second.go(ReferenceMotion::Kind::kCircle, 2.0, b);
  EXPECT_EQ(ra.trace_rows, 2000);
  const std::string ta = slurp(a), tb = slurp(b);
  EXPECT_GT(ta.size(), 100000u);
  EXPECT_TRUE(ta == tb) << "traces differ";
  std::filesystem::remove(a);
  std::filesystem::remove(b);
}

TEST(TargetSimController, StreamEndStopsThenHolds) {
  const std::string path = tempPath("tsc_end");
  TargetRun run;
  // Frames for plan 0..1.5 s (sim 0.5..2.0 s); the run goes on to 3.5 s (< the 2 s rest delay).
  const SimRunResult r = run.go(ReferenceMotion::Kind::kCircle, 3.5, path, 1.5);
  EXPECT_EQ(r.last_drive_return, hal::DriveReturn::kOk);
  const target::Controller& ctl = run.controller.controller();
  EXPECT_EQ(ctl.counters().ends, 1u);
  EXPECT_EQ(ctl.counters().stream_timeouts, 0u) << "END: the silence after it is no fault";
  EXPECT_EQ(ctl.state(), SupervisorState::kHolding);
  const auto cols = readColumns(path);
  const auto& state = cols.at("supervisor");
  // The sequence of states: starting, holding, tracking, stopping, holding.
  std::vector<std::string> seq;
  for (const auto& s : state)
    if (seq.empty() || seq.back() != s) seq.push_back(s);
  EXPECT_EQ(seq,
            (std::vector<std::string>{"starting", "holding", "tracking", "stopping", "holding"}));
  const auto stop_at = std::find(state.begin(), state.end(), "stopping") - state.begin();
  // The last frame is due at sim 2.0 s; the stop follows once it is past by the stream timeout.
  EXPECT_GE(stop_at, 2000);
  EXPECT_LE(stop_at, 2110);
  // Holding: the command stands still and the plant settles.
  const auto q = numbers(cols.at("cmd_r_shoulder_pitch"));
  EXPECT_EQ(q.back(), q[q.size() - 500]);
  const auto x = numbers(cols.at("act_r_wrist_px"));
  EXPECT_NEAR(x.back(), x[x.size() - 200], 1e-3);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace coverbal::sim
