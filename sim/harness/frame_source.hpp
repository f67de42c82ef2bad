// Where a sim run's reference comes from: a stream of TaskFrames in plan time, as the host's
// sampler would send them. The harness delivers each frame to the controller `lead_ns` before
// its plan time (frames travel ahead of when they are due, as over DDS).
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "shared/frames/task_frame.hpp"
#include "shared/model/kinematics.hpp"

namespace coverbal::sim {

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // One line for the trace header ("step l_wrist +0.10 m x at 0.5 s", a file path, ...).
  virtual std::string describe() const = 0;
  // The next frame in plan-time order; false once the source is exhausted.
  virtual bool next(frames::TaskFrame& out) = 0;
  // Closed-loop sources (a host scheduler that produces frames at run time from the robot's
  // measured state): the plant's wrist poses (W) and arm joints (rad, ArmChain order; left,
  // right) at sim time t_ns, after every control tick, in the harness's thread and order
  // (lock-step: deterministic). Default: ignored.
  virtual void observe(std::int64_t t_ns, const std::array<Eigen::Isometry3d, 2>& X_WH,
                       const std::array<model::ArmJoints, 2>& q_arm) {
    (void)t_ns;
    (void)X_WH;
    (void)q_arm;
  }
  // The frame next() handed out that the harness holds until it is due, before each delivery
  // check: a closed-loop source may rewrite it (a correction made since). Default: unchanged.
  virtual void revise(frames::TaskFrame& held) { (void)held; }
};

// No frames: for runs whose frames reach the controller another way (e.g. a target binary whose
// DDS bridge pushes them into its controller while the harness paces the plant in real time).
class EmptyFrameSource final : public FrameSource {
 public:
  std::string describe() const override { return "none (frames arrive outside the harness)"; }
  bool next(frames::TaskFrame&) override { return false; }
};

// Frames of both wrists at a fixed rate, from a function of plan time. Used for the built-in
// reference motions and by tests.
class FunctionFrameSource final : public FrameSource {
 public:
  using Function = void (*)(double t_s, const void* params, frames::TaskFrame& out);
  FunctionFrameSource(std::string description, double rate_hz, double duration_s, Function f,
                      const void* params);
  std::string describe() const override { return description_; }
  bool next(frames::TaskFrame& out) override;

 private:
  std::string description_;
  std::int64_t period_ns_;
  std::int64_t end_ns_;
  Function f_;
  const void* params_;
  std::uint32_t sequence_ = 0;
};

// The built-in reference motions. Positions are offsets from the wrists' rest-pose positions
// (p_W_rest, from FK of the rest pose) so they suit any robot the model describes.
struct ReferenceMotion {
  enum class Kind { kHold, kStep, kCircle } kind = Kind::kHold;
  Eigen::Vector3d p_W_rest_left = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_W_rest_right = Eigen::Vector3d::Zero();
  Eigen::Quaterniond R_W_rest_left = Eigen::Quaterniond::Identity();
  Eigen::Quaterniond R_W_rest_right = Eigen::Quaterniond::Identity();
  // kStep: the right wrist moves by step_m, starting at step_at_s, along a minimum-jerk profile
  // lasting step_duration_s. The default is a step the arm can follow (peak 0.33 m/s; the elbow
  // at ~2/3 of its velocity limit and ~1/2 of its acceleration limit), as the host's forward
  // model makes its references; the target's frame check rejects implied wrist speeds above
  // 5 m/s, so an instantaneous jump would be refused.
  Eigen::Vector3d step_m = Eigen::Vector3d(0.15, 0.0, 0.15);
  double step_at_s = 0.5;
  double step_duration_s = 1.2;
  double circle_radius_m = 0.08;  // kCircle: both wrists, in the x-z plane
  double circle_period_s = 2.0;
  Eigen::Vector3d circle_centre_offset_m = Eigen::Vector3d(0.2, 0.0, 0.2);
};
std::unique_ptr<FrameSource> makeReferenceSource(const ReferenceMotion& motion, double rate_hz,
                                                 double duration_s);
// "hold", "step", "circle".
bool parseReferenceKind(const std::string& name, ReferenceMotion::Kind& out);

// Frames from a CSV file whose columns include the trace's reference columns (ref_plan_time_s,
// ref_l_active, ref_l_hand, ref_l_px .. ref_l_qz, the same for r, ref_gaze_*): a trace replays
// as a frame source. Rows with ref_valid = 0 are skipped. Throws std::runtime_error with
// file:line on malformed input.
class CsvFrameSource final : public FrameSource {
 public:
  explicit CsvFrameSource(const std::string& path);
  std::string describe() const override { return "csv " + path_; }
  bool next(frames::TaskFrame& out) override;

 private:
  std::string path_;
  std::vector<frames::TaskFrame> frames_;  // read at construction (configure time)
  std::size_t index_ = 0;
};

}  // namespace coverbal::sim
