// A stroke the body can follow (issue 21, item 1). A MURML stroke's path and its duration (ACE's
// amplitude law, or the author's) say nothing of this robot's joints: along the target's tracking
// IK a wide or fast path can ask a joint for more speed or acceleration than its limits, and the
// target's joint limiter then cuts the command and the wrist falls behind (a wave 0.35 s late),
// or the IK runs into a joint bound or a self-collision and stops short of the path.
//
// fitStroke predicts that on the target's own commands: the stroke alone, prepared from rest, is
// planned by the motor planner and run through MotorPlanner::trackedWrists (the target's tracking
// IK and joint limiter at the hardware's control period — the joints' velocity and acceleration
// limits applied along the IK's joint path), and the commanded wrist compared with the plan over
// the stroke phase: the predicted error is its RMS (m). Where it exceeds the bound, the stroke is
// adapted, in this order:
//   1. time-scaled (longer by 1.25, 1.5, … up to max_time_scale): the first scale whose
//      predicted error is within the bound;
//   2. else its amplitude reduced about the centre of its path (0.75, 0.5 of it), at the longest
//      scale where lengthening helped (else at its own duration);
//   3. else (neither helps: the IK, not speed, limits it) the candidate with the least error if it
//      is clearly better than the original (error × kClearlyBetter), else unchanged — and the
//      caller warns.
// A keyframe animation keeps its keys' times (its rhythm is what it means: a wave, a nod): only
// its amplitude is reduced, to half at most (KeyframeAnimation::amplitude).
// Deterministic in its inputs; configure-time (a few motor plans and emulations per stroke).
#pragma once

#include "host/motor/motor_planner.hpp"
#include "host/scheduler/gesture_form.hpp"

namespace coverbal::scheduler {

struct StrokeFitConfig {
  // The commanded wrist's RMS error over the stroke that needs no adaptation (m). The planner
  // passes its onset radius: a stroke whose commands stay that close to the plan keeps the
  // executed wrist within the stroke-fidelity goal once the plant's own tracking (a few mm after
  // the calibrated command lead) is added.
  double bound_m = 0.01;
  // Lengthening beyond twice the natural duration no longer makes the same stroke (its speed
  // halved: the movement reads as deliberate rather than as the gesture), so the amplitude gives
  // way beyond it.
  double max_time_scale = 2.0;
  double control_period_s = 1e-3;  // the hardware's (the emulation's step)
};

struct StrokeFit {
  bool checked = false;         // a moving stroke was emulated (not a posture, a failure)
  double natural_s = 0.0;       // the form's stroke duration before the fit
  double duration_s = 0.0;      // after
  double amplitude = 1.0;       // the path's scale about its centre (1: unchanged)
  double error_m = 0.0;         // predicted command RMS over the stroke, as given
  double fitted_error_m = 0.0;  // with the fit
  bool changed() const { return duration_s > natural_s + 1e-9 || amplitude < 1.0; }
  bool withinBound(const StrokeFitConfig& c) const { return fitted_error_m <= c.bound_m; }
};

// window_s: the affiliate's duration (s; ≤ 0: none). The result is the fit in the order above;
// `within` (if given) gets the fit that keeps the stroke within max(its own duration, the window):
// slower only up to the window, then smaller — for where the longer stroke would make the next
// gesture on its arm late.
StrokeFit fitStroke(const motor::MotorPlanner& motor, const GestureForm& form,
                    const StrokeFitConfig& config, double window_s = 0.0,
                    StrokeFit* within = nullptr);
// The form as fitted: stroke duration and (about the path's centre) amplitude.
void applyStrokeFit(const StrokeFit& fit, GestureForm& form);

}  // namespace coverbal::scheduler
