// Sim-in-loop through the whole stack below the target: controller -> Cia402Drives -> virtual
// CAN -> drive emulators -> servos -> Simbody plant, with the trace on disk. (Tracking, faults,
// determinism and stream end with the real controller: tests/sim/controllers.)
#include "sim/harness/sim_harness.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <atomic>
#include <chrono>
#include <thread>
#include <type_traits>

#include "sim/controllers/stand_in_controller.hpp"
#include "sim/controllers/target_sim_controller.hpp"
#include "tests/sim/sim_trace_util.hpp"

namespace coverbal::sim {
namespace {

using namespace coverbal::sim::testing;

// The real controller (target/rt) by default; the stand-in where a test must command the drives
// directly.
template <class Controller>
struct Run {
  explicit Run(const SimSetup& setup = referenceSetup()) : harness(setup), controller(make()) {}
  Controller make() {
    if constexpr (std::is_same_v<Controller, StandInController>)
      return Controller(harness.model(), harness.hardware(), harness.drives(),
                        harness.initialPose(), options.epoch_s);
    else
      return Controller(harness.model(), harness.hardware(), harness.drives(), options.epoch_s);
  }
  SimRunResult go(ReferenceMotion::Kind kind, double duration_s, const std::string& trace = "") {
    motion = motionFor(harness, kind);
    auto frames = makeReferenceSource(motion, 50.0, duration_s);
    options.duration_s = duration_s;
    options.trace_path = trace;
    return harness.run(controller, *frames, options);
  }
  SimRunOptions options;
  SimHarness harness;
  Controller controller;
  ReferenceMotion motion;
};
using SimRun = Run<TargetSimController>;
using StandInRun = Run<StandInController>;

TEST(SimHarness, TraceHeaderRecordsModelConfigAndVersion) {
  const std::string path = tempPath("header");
  SimRun run;
  run.go(ReferenceMotion::Kind::kHold, 0.05, path);
  std::map<std::string, std::string> h;
  for (const auto& [k, v] : readTraceHeader(path)) h[k] = v;
  EXPECT_EQ(h["model"], "coverbal_upper_body");
  EXPECT_NE(h["version"].find("coverbal "), std::string::npos);
  EXPECT_NE(h["sim_config"].find("default_sim.json"), std::string::npos);
  EXPECT_NE(h["sim_config"].find("\"servo_rate_hz\":2000"), std::string::npos);
  EXPECT_NE(h["controller"].find("Cia402Drives"), std::string::npos);
  EXPECT_NE(h["controller"].find("target::Controller"), std::string::npos);
  EXPECT_EQ(h["control_period_ns"], "1000000");
  const auto cols = readColumns(path);
  EXPECT_EQ(cols.at("tick").size(), 50u);
  EXPECT_TRUE(cols.count("act_r_wrist_px") && cols.count("ik_l_elbow") &&
              cols.count("meas_head_tilt"));
  std::filesystem::remove(path);
}

// The target's limiter never commands past a limit, so the stand-in does it here.
TEST(SimHarness, CommandsPastTheLimitsNeverMoveThePlantPastThem) {
  StandInRun run;
  for (const char* name : {"r_elbow", "l_shoulder_roll", "head_pan", "l_hand_grip"}) {
    const int j = run.harness.model().jointIndex(name);
    run.controller.overrideJoint(
        j, run.harness.model().joints()[static_cast<std::size_t>(j)].limits.upper_rad + 0.5);
  }
  const SimRunResult r = run.go(ReferenceMotion::Kind::kCircle, 3.0);
  EXPECT_EQ(r.max_joint_limit_excess_rad, 0.0);
  // The joints did go to their upper limits.
  const int elbow = run.harness.model().jointIndex("r_elbow");
  EXPECT_NEAR(run.harness.rig().plant().position_rad(elbow),
              run.harness.model().joints()[static_cast<std::size_t>(elbow)].limits.upper_rad, 0.03);
}

TEST(SimHarness, TraceRecordsTheLagOfTheWristBehindTheReference) {
  const std::string path = tempPath("lag");
  SimRun run;
  run.go(ReferenceMotion::Kind::kCircle, 6.0, path);
  const auto cols = readColumns(path);
  const auto ref_x = numbers(cols.at("ref_r_px")), ref_z = numbers(cols.at("ref_r_pz"));
  const auto act_x = numbers(cols.at("act_r_wrist_px")), act_z = numbers(cols.at("act_r_wrist_pz"));
  // Best delay (ms) aligning actual to reference over the steady circling (after the ease-in).
  int best = 0;
  double best_err = 1e300;
  for (int lag = 0; lag < 400; ++lag) {
    double err = 0.0;
    for (std::size_t k = 3000; k < act_x.size(); ++k) {
      const std::size_t r = k - static_cast<std::size_t>(lag);
      err += std::pow(act_x[k] - ref_x[r], 2) + std::pow(act_z[k] - ref_z[r], 2);
    }
    if (err < best_err) best_err = err, best = lag;
  }
  // IK, SYNC latency and servo lag: some ms to a hundred-odd (the servos' integral action removes
  // the steady ramp lag of a PD loop, so steady circling shows ~10 ms).
  EXPECT_GE(best, 3);
  EXPECT_LE(best, 200);
  RecordProperty("wrist_lag_ms", best);
  std::filesystem::remove(path);
}

// drives.command_latency_sync_periods reaches the CiA 402 path through the harness: the same
// commanded elbow move (the stand-in's velocity-limited ramp, from the same tick) moves the plant
// exactly 2 SYNC periods (4 ms) later with 3 than with 1, and the same way.
TEST(SimHarness, CommandLatencyDelaysTheCia402DrivesBySyncPeriods) {
  std::vector<double> cmd[2], act[2];
  const int latencies[2] = {1, 3};
  std::int64_t sync_ticks = 0;
  for (int r = 0; r < 2; ++r) {
    SimSetup setup = referenceSetup();
    setup.config.command_latency_sync_periods = latencies[r];
    StandInRun run(setup);
    const int elbow = run.harness.model().jointIndex("l_elbow");
    run.controller.overrideJoint(elbow,
                                 run.harness.initialPose()[static_cast<std::size_t>(elbow)] - 0.3);
    sync_ticks = run.harness.rig().syncPeriod_ns(elbow) / run.harness.controlPeriod_ns();
    const std::string path = tempPath("latency" + std::to_string(latencies[r]));
    run.go(ReferenceMotion::Kind::kHold, 1.0, path);
    const auto cols = readColumns(path);
    cmd[r] = numbers(cols.at("cmd_l_elbow"));
    act[r] = numbers(cols.at("act_l_elbow"));
    std::filesystem::remove(path);
  }
  ASSERT_EQ(sync_ticks, 2);
  // The master commanded the same ramp from the same tick in both runs.
  auto onset = [](const std::vector<double>& v, double by) {
    for (std::size_t k = 0; k < v.size(); ++k)
      if (std::abs(v[k] - v[0]) > by) return static_cast<std::int64_t>(k);
    return std::int64_t{-1};
  };
  ASSERT_GT(onset(cmd[0], 0.01), 0);
  EXPECT_EQ(onset(cmd[0], 0.01), onset(cmd[1], 0.01));
  // The shift (ticks) that best aligns the slow run's elbow with the fast one's over the move.
  const std::int64_t from = onset(cmd[0], 0.01);
  std::int64_t best = -1;
  double best_err = 1e300;
  for (std::int64_t shift = 0; shift <= 20; ++shift) {
    double err = 0.0;
    for (std::int64_t k = from; k < from + 300; ++k)
      err += std::pow(
          act[1][static_cast<std::size_t>(k + shift)] - act[0][static_cast<std::size_t>(k)], 2);
    if (err < best_err) best_err = err, best = shift;
  }
  EXPECT_EQ(best, 2 * sync_ticks);
  // The same move, only later: well under the 2.5 mrad the 2.5 rad/s ramp covers in one tick (what
  // remains is the servos' integral action settling on its own clock, ~0.2 mrad).
  EXPECT_LT(std::sqrt(best_err / 300.0), 1e-3);
}

// A synchronous RPDO takes at least one SYNC: latency 0 is refused on the CiA 402 backend, with
// the config file and the field named; the direct drives take it.
TEST(SimHarness, ZeroCommandLatencyIsRefusedOnTheCia402Backend) {
  SimSetup setup = referenceSetup();
  setup.config.source = "plants/instant.json";
  setup.config.command_latency_sync_periods = 0;
  try {
    SimHarness h(setup);
    FAIL() << "latency 0 was accepted on the CiA 402 backend";
  } catch (const SimConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("plants/instant.json"), std::string::npos) << what;
    EXPECT_NE(what.find("drives.command_latency_sync_periods = 0"), std::string::npos) << what;
    EXPECT_NE(what.find("direct"), std::string::npos) << what;
  }
  setup.backend = DriveBackend::kDirect;
  EXPECT_NO_THROW(SimHarness{setup});
}

}  // namespace
}  // namespace coverbal::sim

namespace coverbal::sim {
namespace {

using namespace coverbal::sim::testing;

// An open-ended run ends at the tick where the stop flag is seen: here set by the progress
// callback after 0.3 s of sim time, so the count is exact.
TEST(SimHarnessPacing, StopFlagEndsAnOpenEndedRun) {
  const std::string path = tempPath("stop");
  SimRun run;
  std::atomic<bool> stop{false};
  run.options.duration_s = 0.0;
  run.options.stop = &stop;
  run.options.progress_interval_s = 0.1;
  run.options.progress = [&](const SimProgress& p) {
    if (p.sim_time_s >= 0.3 - 1e-9) stop.store(true);
  };
  run.motion = motionFor(run.harness, ReferenceMotion::Kind::kHold);
  auto frames = makeReferenceSource(run.motion, 50.0, 10.0);
  run.options.trace_path = path;
  const SimRunResult r = run.harness.run(run.controller, *frames, run.options);
  EXPECT_TRUE(r.stopped);
  EXPECT_EQ(r.ticks, 300);
  EXPECT_EQ(r.trace_rows, 300);
  EXPECT_DOUBLE_EQ(r.sim_time_s, 0.3);
  std::filesystem::remove(path);
}

TEST(SimHarnessPacing, OpenEndedRunWithoutAStopFlagIsRefused) {
  SimRun run;
  run.options.duration_s = 0.0;
  run.motion = motionFor(run.harness, ReferenceMotion::Kind::kHold);
  auto frames = makeReferenceSource(run.motion, 50.0, 1.0);
  EXPECT_THROW(run.harness.run(run.controller, *frames, run.options), std::invalid_argument);
}

// Pacing changes when ticks run, not what they compute: a real-time run writes the very trace of
// an unpaced one, and it was stopped from another thread as a target binary would (the flag is
// only read, so the run ends whenever the thread gets to it; the assertions do not depend on when).
TEST(SimHarnessPacing, RealtimeRunGivesTheUnpacedTraceAndStopsFromAnotherThread) {
  const std::string fast = tempPath("fast"), paced = tempPath("paced");
  SimRun a, b;
  a.go(ReferenceMotion::Kind::kCircle, 0.3, fast);
  b.options.realtime = true;
  const SimRunResult r = b.go(ReferenceMotion::Kind::kCircle, 0.3, paced);
  EXPECT_FALSE(r.stopped);
  EXPECT_EQ(r.ticks, 300);
  EXPECT_TRUE(slurp(fast) == slurp(paced)) << "pacing changed the trace";

  SimRun c;
  std::atomic<bool> stop{false};
  c.options.realtime = true;
  c.options.duration_s = 0.0;
  c.options.stop = &stop;
  EmptyFrameSource frames;  // as a target binary runs it: frames come through its own bridge
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    stop.store(true, std::memory_order_release);
  });
  const SimRunResult rc = c.harness.run(c.controller, frames, c.options);
  stopper.join();
  EXPECT_TRUE(rc.stopped);
  EXPECT_GT(rc.ticks, 0);
  EXPECT_EQ(c.controller.controller().counters().frames_accepted, 0u);
  std::filesystem::remove(fast);
  std::filesystem::remove(paced);
}

}  // namespace
}  // namespace coverbal::sim
