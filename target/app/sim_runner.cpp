#include "target/app/sim_runner.hpp"

#include <chrono>
#include <cmath>

#include "hal/cia402/cia402_drives.hpp"
#include "sim/config/sim_config.hpp"
#include "sim/harness/frame_source.hpp"
#include "sim/harness/sim_harness.hpp"

namespace coverbal::target {
namespace {

std::int64_t realtimeNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// The harness's drives seen in the controller's time base (CLOCK_REALTIME): sim time + offset.
class OffsetDrives final : public hal::JointDrives {
 public:
  explicit OffsetDrives(hal::JointDrives& inner) : inner_(inner) {}
  void setOffset(std::int64_t offset_ns) { offset_ns_ = offset_ns; }
  std::int64_t offset() const { return offset_ns_; }
  int numJoints() const override { return inner_.numJoints(); }
  hal::DriveReturn cycle(std::int64_t now_ns, const double* q_command_rad,
                         double* q_actual_rad) override {
    return inner_.cycle(now_ns - offset_ns_, q_command_rad, q_actual_rad);
  }
  void stopAll() override { inner_.stopAll(); }
  hal::DriveFault fault() const override { return inner_.fault(); }

 private:
  hal::JointDrives& inner_;
  std::int64_t offset_ns_ = 0;
};

}  // namespace

class SimRunner::Impl final : public sim::SimController {
 public:
  Impl(const std::string& urdf, const std::string& hardware)
      : harness_(setup(urdf, hardware)), drives_(harness_.drives()) {}

  static sim::SimSetup setup(const std::string& urdf, const std::string& hardware) {
    sim::SimSetup s;
    s.urdf_path = urdf;
    s.hardware_path = hardware;
    s.config = sim::loadSimConfig(sim::defaultSimConfigPath());
    s.backend = sim::DriveBackend::kCia402;
    return s;
  }

  // --- SimController (sim thread) ---
  std::string describe() const override { return "coverbal-target (DDS bridge)"; }
  void deliver(const frames::TaskFrame&) override {}  // frames come from the bridge
  void tick(std::int64_t now_sim_ns) override {
    controller_->tick(drives_.offset() + now_sim_ns);
    if (quick_stop_.load(std::memory_order_acquire)) {
      drives_.stopAll();
      auto* d = dynamic_cast<cia402::Cia402Drives*>(&harness_.drives());
      bool stopped = d != nullptr;
      for (int b = 0; d && b < d->numBuses(); ++b)
        for (int i = 0; i < d->master(b).numNodes(); ++i)
          if (d->master(b).driveState(i) == cia402::DriveState::kOperationEnabled) stopped = false;
      if (stopped) stopped_.store(true, std::memory_order_release);
    }
  }
  void record(sim::TickRecord& out) const override {
    out.supervisor = toString(controller_->state());
  }

  sim::SimHarness harness_;
  OffsetDrives drives_;
  Controller* controller_ = nullptr;
  sim::EmptyFrameSource frames_;
  std::atomic<bool> stop_{false}, quick_stop_{false}, stopped_{false};
  std::thread thread_;
  std::uint64_t ticks_ = 0;
};

SimRunner::SimRunner(const std::string& urdf_path, const std::string& hardware_path)
    : impl_(std::make_unique<Impl>(urdf_path, hardware_path)) {}

SimRunner::~SimRunner() {
  stop();
}

hal::JointDrives& SimRunner::drives() {
  return impl_->drives_;
}

void SimRunner::start(Controller& controller) {
  impl_->controller_ = &controller;
  impl_->drives_.setOffset(realtimeNs());
  impl_->thread_ = std::thread([this] {
    sim::SimRunOptions o;
    o.duration_s = 0.0;  // open-ended
    o.realtime = true;
    o.stop = &impl_->stop_;
    const sim::SimRunResult r = impl_->harness_.run(*impl_, impl_->frames_, o);
    late_ticks_.store(static_cast<std::uint64_t>(r.late_ticks));
  });
}

void SimRunner::requestQuickStop() {
  impl_->quick_stop_.store(true, std::memory_order_release);
}

bool SimRunner::drivesStopped() const {
  return impl_->stopped_.load(std::memory_order_acquire);
}

void SimRunner::stop() {
  if (!impl_ || !impl_->thread_.joinable()) return;
  impl_->stop_.store(true, std::memory_order_release);
  impl_->thread_.join();
}

std::string SimRunner::describe() const {
  return "Simbody plant in real time, " + std::to_string(impl_->drives_.numJoints()) +
         " emulated CiA 402 drives on virtual CAN";
}

}  // namespace coverbal::target
