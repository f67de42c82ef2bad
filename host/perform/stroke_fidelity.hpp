// How faithfully an arm executed a gesture's stroke: its executed stroke end, the wrist error over
// the stroke phase and the path lag over it (issue 21, item 2). The stroke onset alone hides a
// stroke that starts on time and then lags or cuts its path short.
//
// Definitions (all times executed plan time, s; positions in W, m):
//
// Stroke end, reached. Let [S0, S1] be the plan's stroke phase in executed time (the motor
// program's stroke, shifted by the command lead) and p_end the planned wrist at S1. A sample is
// inside when the wrist is within `radius_m` of p_end, outside once it is farther than
// radius_m · (1 + kHysteresis); an entry is a change from outside to inside. The plan makes k
// entries over [S0, S1] (one for a path that ends away from where it began, k ≥ 1 for a wave
// that returns through its end). The actual wrist reached its stroke end at its k-th entry,
// counted from its executed stroke onset (the planned S0 where the onset was missed) with the
// plan's inside/outside state there; none by S1 + window_after_s: the stroke end was MISSED.
// k = 0 (the whole stroke stays within the radius of its end, a stroke shorter than the
// criterion): no stroke end to time.
//
// Stroke end, timed. A stroke decelerates into its end, so the time a wrist with a static offset
// of a few mm (the PD drives' sag) enters a 10 mm ball there moves by offset / speed — tens of ms
// for a sag the onset criterion tolerates. The executed stroke end is therefore S1 + the
// velocity-alignment lag (stroke_onset.hpp: offset-independent) over the stroke's end: its last
// kEndWindow_s (at most the whole stroke) and kEndTail_s after S1, where the actual settles.
// Where that alignment has no minimum (the actual does not follow the plan's path there), the
// error is the reached time minus the plan's own k-th entry.
//
// Stroke-phase error. RMS and max of |actual − plan| over the samples in [S0, S1] where the plan
// commands the arm.
//
// Stroke path lag. velocityAlignmentLag (stroke_onset.hpp) over [S0, S1]: the shift that best
// aligns the actual wrist velocity with the plan's, independent of static sag.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <vector>

#include "host/perform/stroke_onset.hpp"

namespace coverbal::perform {

struct StrokeFidelity {
  double planned_start_s = 0.0, planned_end_s = 0.0;   // [S0, S1]
  int planned_entries = 0;                             // k
  std::optional<double> planned_end_entry_s;           // the plan's k-th entry (k ≥ 1)
  std::optional<double> end_reached_s;                 // the actual's k-th entry
  std::optional<double> end_lag_s;                     // alignment lag over the stroke's end
  std::optional<double> executed_end_s;                // S1 + end lag (see above)
  double end_closest_m = 0.0, end_closest_at_s = 0.0;  // closest approach to p_end after S0
  std::size_t samples = 0;
  double rms_m = 0.0, max_m = 0.0, max_at_s = 0.0;
  std::optional<double> path_lag_s;  // + late
  // executed − planned stroke end (s, + late); nullopt when either is missing.
  std::optional<double> endErrorS() const {
    if (!executed_end_s) return std::nullopt;
    return *executed_end_s - planned_end_s;
  }
  bool endMissed() const { return planned_entries > 0 && !end_reached_s; }
};

// t_s: uniform sample times; p_act_W, p_plan_W: the actual and planned wrist at them (plan NaN
// where it does not command the arm). p_end_W: the planned wrist at planned_end_s.
// search_from_s: the executed stroke onset (or planned_start_s where it was missed).
StrokeFidelity measureStrokeFidelity(const std::vector<double>& t_s,
                                     const std::vector<Eigen::Vector3d>& p_act_W,
                                     const std::vector<Eigen::Vector3d>& p_plan_W,
                                     const Eigen::Vector3d& p_end_W, double planned_start_s,
                                     double planned_end_s, double search_from_s,
                                     const StrokeOnsetCriterion& criterion = {});

// Goals of issue 21 on the plant: the stroke-phase wrist RMS and the stroke-end error.
inline constexpr double kStrokeRmsGoal_m = 0.015;
// The stroke's end over which its timing is aligned: a typical stroke's deceleration (MURML
// strokes last 0.2–1 s) and the servo's settling after it (several time constants of a 3–10 Hz
// drive).
inline constexpr double kEndWindow_s = 0.3;
inline constexpr double kEndTail_s = 0.15;
inline constexpr double kStrokeEndGoal_s = 0.030;

}  // namespace coverbal::perform
