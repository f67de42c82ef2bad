// Frame sampling: a MotorPlan → the TaskFrames sent to the target, at rate r (default 20 frames/s)
// with the three strategies of Salem et al. (2012):
//   1. kSegmentEnds — only the end poses of movement segments and phases (every local motor
//      program's start and end), leaving the path between them to the target's interpolation;
//   2. kEveryNth — every n-th frame of the rate-r grid (n = 1: every frame; or the largest n whose
//      worst deviation stays within the tolerance);
//   3. kAdaptive — as few frames of the rate-r grid (plus segment ends) as keep the target's
//      interpolation within the tolerance of the plan: refinement at the worst deviation, then a
//      pruning pass. Greedy, so few rather than provably fewest.
// Every strategy also places a frame at each switch of a discrete field (hand shape, activity) and
// at the plan's start and end, so those switch at the planned time.
//
// The deviation is that of the target's interpolation (shared/frames/frame_interpolation.hpp, the
// same code the target runs) from the plan, checked on a grid at check_rate_hz: wrist position
// (m) and orientation angle (rad) of each active arm, and the gaze direction seen from the head
// (MotorPlan::gazeOrigin_W; rad, against the orientation tolerance: the gaze point itself may be
// metres away, where 2 mm is no meaningful error). Host-side, allocates; not for the RT path.
#pragma once

#include <cstdint>
#include <numbers>
#include <vector>

#include "host/motor/motor_plan.hpp"
#include "shared/frames/task_frame.hpp"

namespace coverbal::motor {

enum class SamplingStrategy { kSegmentEnds = 1, kEveryNth = 2, kAdaptive = 3 };

struct SamplingOptions {
  SamplingStrategy strategy = SamplingStrategy::kAdaptive;
  double rate_hz = 20.0;
  int every_n = 1;  // strategy 2; 0: the largest n within the tolerance
  double tolerance_position_m = 0.002;
  double tolerance_orientation_rad = 2.0 * std::numbers::pi / 180.0;
  double check_rate_hz = 100.0;  // deviation grid
  // Strategy 3 refines until the deviation is below this fraction of the tolerance, so that the
  // deviation between check points stays within the tolerance too.
  double tolerance_margin = 0.97;
  std::uint64_t utterance_id = 0;
  std::uint32_t first_sequence = 0;
};

struct Deviation {
  double position_m = 0.0;
  double position_at_s = 0.0;
  double orientation_rad = 0.0;
  double orientation_at_s = 0.0;
  double gaze_m = 0.0;    // gaze point distance (m), for reports
  double gaze_rad = 0.0;  // gaze direction seen from MotorPlan::gazeOrigin_W (checked)
};

struct SamplingReport {
  SamplingStrategy strategy = SamplingStrategy::kAdaptive;
  std::size_t samples = 0;
  int every_n = 0;  // strategy 2: the n used
  Deviation worst;  // of the target-side interpolation from the plan, on the check grid
  bool within_tolerance = false;
};

class FrameSampler {
 public:
  // Throws MotorError for non-positive rates or tolerances.
  static std::vector<frames::TaskFrame> sample(const MotorPlan& plan,
                                               const SamplingOptions& options,
                                               SamplingReport& report);
  // Independent measurement: worst deviation of the target's interpolation of `frames` from the
  // plan, evaluated afresh at rate_hz over the frames' span.
  static Deviation measure(const MotorPlan& plan, const std::vector<frames::TaskFrame>& frames,
                           double rate_hz);
  // The frame of the plan at t_ns (plan evaluated at exactly that time).
  static frames::TaskFrame frameAt(const MotorPlan& plan, std::int64_t t_ns,
                                   double w_position = 1.0);
};

}  // namespace coverbal::motor
