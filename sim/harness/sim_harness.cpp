#include "sim/harness/sim_harness.hpp"

#include <time.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace coverbal::sim {

namespace {

cia402::EmulatedRobotOptions robotOptions(const can::VirtualBusOptions& bus) {
  cia402::EmulatedRobotOptions o;
  o.follow = cia402::FollowMode::kExternal;
  o.bus = bus;
  return o;
}

// Sleeps until `offset_ns` after `start` on CLOCK_MONOTONIC (absolute deadline, so sleeping never
// accumulates drift). Returns true when the deadline had already passed by more than late_ns.
bool paceTo(const timespec& start, std::int64_t offset_ns, std::int64_t late_ns) {
  const std::int64_t deadline_ns =
      static_cast<std::int64_t>(start.tv_sec) * 1'000'000'000 + start.tv_nsec + offset_ns;
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  const std::int64_t now_ns = static_cast<std::int64_t>(now.tv_sec) * 1'000'000'000 + now.tv_nsec;
  if (now_ns >= deadline_ns) return now_ns - deadline_ns > late_ns;
  timespec t{};
  t.tv_sec = static_cast<time_t>(deadline_ns / 1'000'000'000);
  t.tv_nsec = static_cast<long>(deadline_ns % 1'000'000'000);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &t, nullptr) == EINTR) {
  }
  return false;
}

}  // namespace

SimHarness::SimHarness(const SimSetup& setup)
    : setup_(setup),
      hw_(config::loadHardwareConfig(setup.hardware_path)),
      model_(config::loadRobot(setup.urdf_path, hw_)) {
  if (setup.backend == DriveBackend::kCia402 && setup.config.command_latency_sync_periods < 1)
    throw SimConfigError(
        setup.config.source + ": drives.command_latency_sync_periods = " +
        std::to_string(setup.config.command_latency_sync_periods) +
        " cannot be realised by the CiA 402 drives: a synchronous RPDO is applied at the next "
        "SYNC at the earliest, so set it to 1 or more (0 is only for the direct drive backend)");
  q_initial_ = config::restPose(model_, hw_);
  for (const auto& [name, q] : setup.config.initial_pose_rad) {
    const int j = model_.jointIndex(name);
    if (j < 0)
      throw SimConfigError(setup.config.source + ": initial_pose_rad names unknown joint '" + name +
                           "'");
    const auto& lim = model_.joints()[static_cast<std::size_t>(j)].limits;
    if (!(q >= lim.lower_rad && q <= lim.upper_rad))
      throw SimConfigError(setup.config.source + ": initial_pose_rad." + name + " = " +
                           std::to_string(q) + " lies outside the joint's limits");
    q_initial_[static_cast<std::size_t>(j)] = q;
  }
  rig_ = std::make_unique<SimRig>(model_, setup.urdf_path, hw_, setup.config);
  rig_->reset(q_initial_);
  if (setup.backend == DriveBackend::kCia402) {
    robot_ =
        std::make_unique<cia402::EmulatedRobot>(model_, hw_, robotOptions(setup.bus), q_initial_);
    coupling_ =
        std::make_unique<DriveCoupling>(*rig_, *robot_, setup.config.command_latency_sync_periods);
    cia402_drives_ = std::make_unique<cia402::Cia402Drives>(model_, hw_, robot_->masterBuses());
  } else {
    direct_drives_ =
        std::make_unique<DirectDrives>(*rig_, setup.config.command_latency_sync_periods);
  }
}

SimHarness::~SimHarness() = default;

hal::JointDrives& SimHarness::drives() {
  if (cia402_drives_) return *cia402_drives_;
  return *direct_drives_;
}

void SimHarness::injectFault(const DriveFaultInjection& f) {
  if (coupling_)
    coupling_->injectFault(f.joint, f.emcy_error_code);
  else
    direct_drives_->injectFault(f.joint, f.emcy_error_code);
}

SimRunResult SimHarness::run(SimController& controller, FrameSource& frames,
                             const SimRunOptions& o) {
  if (ran_ && coupling_)
    throw std::logic_error(
        "SimHarness::run: the CiA 402 backend runs once per harness (its masters boot once)");
  ran_ = true;
  if (!(o.duration_s > 0.0) && o.stop == nullptr)
    throw std::invalid_argument(
        "sim: an open-ended run (duration_s <= 0) needs SimRunOptions::stop to end it");
  for (const auto& f : o.faults)
    if (f.joint < 0 || f.joint >= model_.numJoints())
      throw std::invalid_argument("sim: fault injection names joint " + std::to_string(f.joint) +
                                  "; the model has " + std::to_string(model_.numJoints()));
  rig_->reset(q_initial_);
  if (coupling_) coupling_->start();
  if (direct_drives_) direct_drives_->reset();

  const std::int64_t period = rig_->controlPeriod_ns();
  const std::int64_t ticks =
      o.duration_s > 0.0 ? static_cast<std::int64_t>(
                               std::llround(o.duration_s * 1e9 / static_cast<double>(period)))
                         : std::numeric_limits<std::int64_t>::max();
  const auto epoch_ns = static_cast<std::int64_t>(std::llround(o.epoch_s * 1e9));
  const auto lead_ns = static_cast<std::int64_t>(std::llround(o.frame_lead_s * 1e9));
  const auto progress_every = std::max<std::int64_t>(
      1, static_cast<std::int64_t>(
             std::llround(o.progress_interval_s * 1e9 / static_cast<double>(period))));
  std::vector<std::int64_t> fault_tick;
  for (const auto& f : o.faults)
    fault_tick.push_back(
        static_cast<std::int64_t>(std::llround(f.at_s * 1e9 / static_cast<double>(period))));

  TraceWriter trace;
  if (!o.trace_path.empty()) {
    TraceHeader h;
    h.model_name = model_.name();
    h.urdf_path = setup_.urdf_path;
    h.hardware_path = setup_.hardware_path;
    h.sim_config = setup_.config.source + " " + describe(setup_.config);
    h.frame_source = frames.describe();
    h.controller = controller.describe() +
                   (coupling_ ? "; drives: Cia402Drives over virtual CAN" : "; drives: direct");
    h.control_period_ns = period;
    trace.open(o.trace_path, h, model_);
  }

  TickRecord rec(model_.numJoints());
  model::ArmData arm_data;
  model::ArmJoints q_arm;
  std::array<model::ArmJoints, 2> q_arms{model::ArmJoints::Zero(), model::ArmJoints::Zero()};
  frames::TaskFrame pending;
  bool have_pending = frames.next(pending);
  bool stream_ended = false;
  SimRunResult result;
  const auto wall_start = std::chrono::steady_clock::now();
  auto wall = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  };

  timespec pace_start{};
  if (o.realtime) clock_gettime(CLOCK_MONOTONIC, &pace_start);
  std::int64_t k = 0;
  for (; k < ticks; ++k) {
    if (o.stop && o.stop->load(std::memory_order_acquire)) {
      result.stopped = true;
      break;
    }
    const std::int64_t now = k * period;
    if (o.realtime && paceTo(pace_start, now, period)) ++result.late_ticks;
    // Frames due (by plan time, shifted to the sim clock) within the lead are handed over.
    if (have_pending) frames.revise(pending);
    while (have_pending && epoch_ns + pending.plan_time_ns - lead_ns <= now) {
      controller.deliver(pending);
      have_pending = frames.next(pending);
    }
    if (!have_pending && !stream_ended) {
      controller.endOfStream();
      stream_ended = true;
    }
    for (std::size_t i = 0; i < o.faults.size(); ++i)
      if (fault_tick[i] == k) injectFault(o.faults[i]);
    controller.tick(now);
    if (coupling_) coupling_->drivesStep(now);
    rig_->advanceControlPeriod();
    if (coupling_) coupling_->publishActuals();

    rec.tick = k;
    rec.now_ns = now;
    controller.record(rec);
    result.last_drive_return = static_cast<hal::DriveReturn>(rec.drive_return);
    rig_->plant().positions(rec.q_actual.data());
    for (int j = 0; j < model_.numJoints(); ++j) {
      const auto& lim = model_.joints()[static_cast<std::size_t>(j)].limits;
      const double q = rec.q_actual[static_cast<std::size_t>(j)];
      result.max_joint_limit_excess_rad =
          std::max({result.max_joint_limit_excess_rad, q - lim.upper_rad, lim.lower_rad - q});
    }
    for (int s = 0; s < model::kNumArms; ++s) {
      const model::ArmChain& chain = model_.arm(static_cast<model::Side>(s));
      for (int i = 0; i < model::kArmDof; ++i)
        q_arm[i] = rec.q_actual[static_cast<std::size_t>(chain.joint_index[i])];
      model::forwardKinematics(chain, q_arm, arm_data);
      rec.X_WH_actual[static_cast<std::size_t>(s)] = arm_data.X_WT;
      q_arms[static_cast<std::size_t>(s)] = q_arm;
    }
    // The plant's state at the period's end.
    frames.observe(now + period, rec.X_WH_actual, q_arms);
    if (trace.isOpen() && !trace.write(rec))
      throw std::runtime_error(o.trace_path + ": error: writing the trace failed (disk full?)");
    if (o.progress && ((k + 1) % progress_every == 0 || k + 1 == ticks))
      o.progress({k + 1, 1e-9 * static_cast<double>(now + period), o.duration_s, wall()});
  }
  result.ticks = k;
  result.sim_time_s = 1e-9 * static_cast<double>(k * period);
  result.wall_time_s = wall();
  result.realtime_factor = result.wall_time_s > 0.0 ? result.sim_time_s / result.wall_time_s : 0.0;
  result.trace_rows = trace.rows();
  result.stop_clamps = rig_->stopClamps();
  trace.close();
  return result;
}

}  // namespace coverbal::sim
