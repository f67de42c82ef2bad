// The run-time scheduler (host/scheduler/runtime_scheduler.hpp) as the sim harness's frame source:
// the harness hands it the plant's wrists and arm joints after every tick and takes the frames it
// produces, in lock-step (deterministic). Sim time t maps to plan time t − epoch.
#pragma once

#include <string>

#include "host/scheduler/runtime_scheduler.hpp"
#include "sim/harness/frame_source.hpp"

namespace coverbal::perform {

class LiveFrameSource final : public sim::FrameSource {
 public:
  // `scheduler` must outlive the source.
  LiveFrameSource(scheduler::RuntimeScheduler& scheduler, double epoch_s, std::string description)
      : scheduler_(scheduler), epoch_s_(epoch_s), description_(std::move(description)) {}
  std::string describe() const override { return description_; }
  bool next(frames::TaskFrame& out) override { return scheduler_.next(out); }
  void observe(std::int64_t t_ns, const std::array<Eigen::Isometry3d, 2>& X_WH,
               const std::array<model::ArmJoints, 2>& q_arm) override {
    scheduler_.observe(1e-9 * static_cast<double>(t_ns) - epoch_s_,
                       {X_WH[0].translation(), X_WH[1].translation()}, q_arm);
  }
  void revise(frames::TaskFrame& held) override { scheduler_.revise(held); }

 private:
  scheduler::RuntimeScheduler& scheduler_;
  double epoch_s_;
  std::string description_;
};

}  // namespace coverbal::perform
