#include "target/app/target_app.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <thread>

#include "hal/cia402/cia402_drives.hpp"
#include "hal/cia402/emulated_robot.hpp"
#include "target/app/sim_runner.hpp"

namespace coverbal::target {
namespace {

namespace fs = std::filesystem;

std::int64_t monotonicNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// A readable regular file, or ConfigError naming the option and the file.
void requireFile(const std::string& path, const char* what) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) throw ConfigError(std::string(what) + " '" + path + "': no such file");
  if (!fs::is_regular_file(st))
    throw ConfigError(std::string(what) + " '" + path + "': not a file");
  std::ifstream in(path);
  if (!in) throw ConfigError(std::string(what) + " '" + path + "': cannot be read (permissions?)");
}

// Every drive of every master out of "operation enabled".
bool mastersStopped(cia402::Cia402Drives& d) {
  for (int b = 0; b < d.numBuses(); ++b) {
    const cia402::Cia402Master& m = d.master(b);
    for (int i = 0; i < m.numNodes(); ++i)
      if (m.driveState(i) == cia402::DriveState::kOperationEnabled) return false;
  }
  return true;
}

// The robot's CAN buses through SocketCAN.
class SocketCanStack final : public DriveStack {
 public:
  SocketCanStack(const model::RobotModel& model, const config::HardwareConfig& hw)
      : buses_(cia402::openSocketCanBuses(hw)) {
    std::vector<can::CanBus*> raw;
    for (auto& b : buses_) raw.push_back(b.get());
    drives_ = std::make_unique<cia402::Cia402Drives>(model, hw, raw);
    names_ = std::to_string(hw.buses.size()) + " SocketCAN bus(es):";
    for (const auto& b : hw.buses) names_ += " " + b.name;
  }
  hal::JointDrives& drives() override { return *drives_; }
  bool allStopped() const override { return mastersStopped(*drives_); }
  std::string describe() const override { return names_; }
  std::string faultReason() const override { return drives_->faultReason(); }

 private:
  std::vector<std::unique_ptr<can::CanBus>> buses_;
  std::unique_ptr<cia402::Cia402Drives> drives_;
  std::string names_;
};

// Virtual CAN buses with one emulated CiA 402 drive per node (ideal followers), the same master
// code as on the robot.
class VirtualCanStack final : public DriveStack {
 public:
  VirtualCanStack(const model::RobotModel& model, const config::HardwareConfig& hw,
                  const std::vector<double>& q_initial_rad)
      : robot_(model, hw, cia402::EmulatedRobotOptions{}, q_initial_rad),
        drives_(model, hw, robot_.masterBuses()) {
    robot_.setTime(0);
  }
  hal::JointDrives& drives() override { return drives_; }
  void afterCycle(std::int64_t now_ns) override { robot_.step(now_ns); }
  bool allStopped() const override {
    return robot_.allStopped() && mastersStopped(const_cast<cia402::Cia402Drives&>(drives_));
  }
  std::string describe() const override {
    return std::to_string(robot_.numBuses()) + " virtual CAN bus(es), " +
           std::to_string(robot_.numJoints()) + " emulated CiA 402 drives";
  }
  std::string faultReason() const override { return drives_.faultReason(); }

 private:
  cia402::EmulatedRobot robot_;
  cia402::Cia402Drives drives_;
};

}  // namespace

// The controller stamps its ticks with CLOCK_REALTIME (the time base of utterance epochs), which
// may be slewed or stepped by PTP/chrony; the CAN bus schedule (SYNC period, heartbeat and SDO
// timeouts) must not jump with it. The drives see CLOCK_MONOTONIC instead, read once per cycle.
class TargetApp::MonotonicDrives final : public hal::JointDrives {
 public:
  MonotonicDrives(hal::JointDrives& inner, const Clock& clock) : inner_(inner), clock_(clock) {}
  int numJoints() const override { return inner_.numJoints(); }
  hal::DriveReturn cycle(std::int64_t now_ns, const double* q_command_rad,
                         double* q_actual_rad) override {
    (void)now_ns;
    last_ns_ = clock_.nowNs();
    return inner_.cycle(last_ns_, q_command_rad, q_actual_rad);
  }
  void stopAll() override { inner_.stopAll(); }
  hal::DriveFault fault() const override { return inner_.fault(); }
  std::int64_t lastNs() const { return last_ns_; }  // the time of the last cycle

 private:
  hal::JointDrives& inner_;
  const Clock& clock_;
  std::int64_t last_ns_ = 0;
};

#if !COVERBAL_TARGET_WITH_SIM
// Without the sim no SimRunner is ever made (configure() refuses --sim); TargetApp's member
// still needs its destructor.
class SimRunner::Impl {};
SimRunner::~SimRunner() = default;
#endif

std::string shippedFile(const std::string& relative) {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path().parent_path() / "share" / "coverbal" / relative;
    if (fs::exists(installed, ec)) return installed.string();
  }
  // Build tree: the repository's files.
  const std::string top = relative.substr(0, relative.find('/'));
  const std::string rest = relative.substr(relative.find('/') + 1);
  const std::string dir = top == "dds" ? "shared/msgs/dds" : "shared/" + top;
  return std::string(COVERBAL_SOURCE_DIR) + "/" + dir + "/" + rest;
}

// The RT thread's tick: the controller, then whatever the drive stack must do after the cycle.
class TargetApp::Loop final : public Tickable {
 public:
  Loop(Controller& c, DriveStack& s, const MonotonicDrives& d)
      : controller_(c), stack_(s), drives_(d) {}
  void tick(std::int64_t now_ns, const TickTiming& timing) override {
    controller_.tick(now_ns, timing);
    stack_.afterCycle(drives_.lastNs());
  }

 private:
  Controller& controller_;
  DriveStack& stack_;
  const MonotonicDrives& drives_;
};

TargetApp::TargetApp(TargetOptions options) : options_(std::move(options)) {}

TargetApp::~TargetApp() {
  if (bridge_) bridge_->stop();
  if (rt_) rt_->stop();
#if COVERBAL_TARGET_WITH_SIM
  if (sim_) sim_->stop();
#endif
}

std::uint64_t TargetApp::missedTicks() const {
#if COVERBAL_TARGET_WITH_SIM
  if (sim_) return sim_->lateTicks();
#endif
  return rt_ ? rt_->overruns() : 0;
}

void TargetApp::configure() {
  urdf_path_ = options_.urdf_path.empty() ? shippedFile("robots/coverbal_upper_body.urdf")
                                          : options_.urdf_path;
  hardware_path_ = options_.hardware_path.empty()
                       ? shippedFile("robots/coverbal_upper_body.hardware.json")
                       : options_.hardware_path;
  requireFile(urdf_path_, "--urdf");
  requireFile(hardware_path_, "--hardware");
  try {
    hw_ = config::loadHardwareConfig(hardware_path_);
    model_ = std::make_unique<model::RobotModel>(config::loadRobot(urdf_path_, hw_));
  } catch (const std::exception& e) {
    throw ConfigError(e.what());
  }
  rate_hz_ = options_.rate_hz > 0.0 ? options_.rate_hz : hw_.control_rate_hz;
  if (!(rate_hz_ >= 10.0 && rate_hz_ <= 20000.0))
    throw ConfigError(hardware_path_ + ": control_rate_hz " + std::to_string(rate_hz_) +
                      ": expected 10..20000 Hz (or give --rate)");
  if (model_->numJoints() > kMaxStateJoints)
    throw ConfigError(urdf_path_ + ": " + std::to_string(model_->numJoints()) +
                      " joints, coverbal-target supports at most " +
                      std::to_string(kMaxStateJoints));

  try {
    dds_ = msgs::DdsSettings::fromEnvironment();
  } catch (const std::exception& e) {
    throw ConfigError(e.what());
  }
  if (options_.dds_domain) dds_.domain_id = *options_.dds_domain;
  if (!options_.partition.empty()) {
    if (options_.partition.find_first_of("*?[]\\") != std::string::npos)
      throw ConfigError("--partition '" + options_.partition +
                        "': expected a name without wildcards (one per robot)");
    dds_.partition = options_.partition;
  }
  if (!options_.dds_profile.empty()) {
    // One file, or several separated by commas (e.g. network.xml,secure.xml), applied in order.
    std::string uri, list = options_.dds_profile;
    for (std::size_t start = 0; start <= list.size();) {
      const std::size_t comma = std::min(list.find(',', start), list.size());
      const std::string file = list.substr(start, comma - start);
      requireFile(file, "--dds");
      uri += (uri.empty() ? "file://" : ",file://") + fs::absolute(file).string();
      start = comma + 1;
    }
    dds_.config_uri = uri;
  } else if (const char* env = std::getenv("CYCLONEDDS_URI"); env && *env) {
    dds_.config_uri = env;
  } else {
    const std::string loopback = shippedFile("dds/loopback.xml");
    requireFile(loopback, "shipped DDS loopback profile");
    dds_.config_uri = "file://" + loopback;
  }
#if !COVERBAL_TARGET_WITH_SIM
  if (options_.drives == DriveMode::kSim)
    throw ConfigError(
        "--sim: this build of coverbal-target has no simulation (configured with "
        "COVERBAL_BUILD_SIM=OFF); use --virtual-can for emulated drives without hardware");
#endif
}

void TargetApp::start() {
  const std::vector<double> rest = config::restPose(*model_, hw_);
  BridgeConfig bc;
  bc.dds = dds_;
  for (const auto& j : model_->joints()) bc.joint_names.push_back(j.name);
#if COVERBAL_TARGET_WITH_SIM
  if (options_.drives == DriveMode::kSim) {
    // The harness ticks at the hardware file's control rate.
    try {
      sim_ = std::make_unique<SimRunner>(urdf_path_, hardware_path_);
    } catch (const std::exception& e) {
      throw std::runtime_error(std::string("--sim: ") + e.what());
    }
    ControllerConfig cc;
    cc.rate_hz = hw_.control_rate_hz;
    rate_hz_ = hw_.control_rate_hz;
    controller_ = std::make_unique<Controller>(*model_, hw_, sim_->drives(), cc);
    bridge_ = std::make_unique<Bridge>(bc, *controller_);
    sim_->start(*controller_);
    bridge_->start();
    return;
  }
#endif
  switch (options_.drives) {
    case DriveMode::kSocketCan:
      try {
        stack_ = std::make_unique<SocketCanStack>(*model_, hw_);
      } catch (const std::exception& e) {
        throw std::runtime_error(std::string(e.what()) +
                                 " (is the interface up? `ip link set can0 up type can bitrate "
                                 "1000000`; without hardware use --virtual-can)");
      }
      break;
    case DriveMode::kVirtualCan:
      stack_ = std::make_unique<VirtualCanStack>(*model_, hw_, rest);
      break;
    case DriveMode::kSim:
      throw std::runtime_error("--sim is not available in this build");
  }
  ControllerConfig cc;
  cc.rate_hz = rate_hz_;
  drives_ = std::make_unique<MonotonicDrives>(stack_->drives(), deadline_clock_);
  controller_ = std::make_unique<Controller>(*model_, hw_, *drives_, cc);
  loop_ = std::make_unique<Loop>(*controller_, *stack_, *drives_);

  bridge_ = std::make_unique<Bridge>(bc, *controller_);

  RtThreadConfig rc;
  rc.period_ns = static_cast<std::int64_t>(std::llround(1e9 / rate_hz_));
  rc.priority = options_.priority;
  rc.cpu = options_.cpu;
  rc.lock_memory = options_.lock_memory;
  rt_ = std::make_unique<RtThread>(rc, *loop_, deadline_clock_, &stamp_clock_);
  rt_->start();  // warnings (no SCHED_FIFO, no mlockall) go to stderr; it runs anyway
  bridge_->start();
}

bool TargetApp::pollReady(std::string* why) const {
  const ControllerStatus s = controller_->status();
  if (s.state == SupervisorState::kFault) {
    *why = "drive fault while enabling: " + faultReason();
    return false;
  }
  why->clear();
  return s.state != SupervisorState::kStarting;
}

ShutdownReport TargetApp::shutdown() {
  ShutdownReport r;
  if (!rt_ && !sim_) return r;
  // No new commands from DDS; from here this thread is the command queue's only producer.
  bridge_->stop();
  msgs::UtteranceCommand stop;
  stop.kind = msgs::CommandKind::kStop;
  controller_->pushCommand(stop);
  // The arms decelerate within their acceleration limits and hold (a few hundred ms at most).
  const std::int64_t give_up = monotonicNs() + 5'000'000'000;
  for (;;) {
    const ControllerStatus s = controller_->status();
    const bool moving = s.state == SupervisorState::kTracking ||
                        s.state == SupervisorState::kStopping ||
                        s.state == SupervisorState::kResting;
    // RESTING is left for HOLDING by the STOP; wait for a tick that has seen the command.
    if (!moving && s.counters.stops > 0) {
      r.held = true;
      break;
    }
    if (s.state == SupervisorState::kStarting || s.state == SupervisorState::kFault) break;
    if (monotonicNs() > give_up) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
#if COVERBAL_TARGET_WITH_SIM
  if (sim_) {
    // The sim thread owns the emulated drives: it sends the quick stop and reports back.
    r.final_state = controller_->status().state;
    sim_->requestQuickStop();
    const std::int64_t until = monotonicNs() + 2'000'000'000;
    while (!sim_->drivesStopped() && monotonicNs() < until)
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    r.drives_stopped = sim_->drivesStopped();
    sim_->stop();
    return r;
  }
#endif
  rt_->stop();
  r.final_state = controller_->state();
  // Quick stop to every drive; keep the bus cycling (this thread now owns the drives) until the
  // drives have left "operation enabled", at most 1 s.
  hal::JointDrives& d = stack_->drives();
  d.stopAll();
  std::vector<double> none(static_cast<std::size_t>(d.numJoints()),
                           std::numeric_limits<double>::quiet_NaN());
  std::vector<double> actual(none.size(), 0.0);
  const std::int64_t period_ns = static_cast<std::int64_t>(std::llround(1e9 / rate_hz_));
  const std::int64_t end = monotonicNs() + 1'000'000'000;
  int cycles_stopped = 0;
  while (monotonicNs() < end && cycles_stopped < 20) {
    drives_->cycle(0, none.data(), actual.data());
    stack_->afterCycle(drives_->lastNs());
    cycles_stopped = stack_->allStopped() ? cycles_stopped + 1 : 0;
    std::this_thread::sleep_for(std::chrono::nanoseconds(period_ns));
  }
  r.drives_stopped = stack_->allStopped();
  return r;
}

std::string TargetApp::summary() const {
  char rate[32];
  std::snprintf(rate, sizeof rate, "%.0f Hz", rate_hz_);
  std::string drives = stack_ ? stack_->describe() : std::string("no drives");
#if COVERBAL_TARGET_WITH_SIM
  if (sim_) drives = sim_->describe();
#endif
  std::string s = "robot '" + hw_.robot + "' (" + std::to_string(model_->numJoints()) +
                  " joints, " + urdf_path_ + ", " + hardware_path_ + "); " + drives +
                  "; DDS domain " + std::to_string(dds_.domain_id) + " partition '" +
                  dds_.partition + "' (" + dds_.config_uri + "); " + rate;
  if (rt_)
    s += std::string("; ") + (rt_->realtimeScheduling() ? "SCHED_FIFO" : "normal scheduling") +
         (rt_->memoryLocked() ? ", memory locked" : ", memory not locked");
  return s;
}

}  // namespace coverbal::target
