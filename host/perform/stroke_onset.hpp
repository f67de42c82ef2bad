// The executed stroke onset of a gesture on the (simulated) robot, and its definition.
//
// Definition. Let T_p be the planned stroke onset (executed plan time, s: the scheduler's
// GesturePhases::stroke_start_s, which it places on the affiliate's onset) and p* the planned
// wrist position at the stroke start (the motor plan at T_p, in command time T_p − command lead).
// The executed stroke onset is the first time t ≥ t_search (the gesture's planned preparation
// start) at which the actual wrist (forward kinematics of the plant's joints) comes within
// `radius_m` (1 cm) of p*, having been farther than that at the previous sample. The search
// ends at T_p + `window_after_s`: a wrist that has not arrived by then has MISSED the stroke
// onset — an error, reported as such, never a number. If the wrist is already within the radius
// when the search starts (a preparation shorter than the radius), the onset is the search start
// and the measurement says so. Samples are the trace's ticks (1 ms); between two samples the
// crossing time is interpolated linearly in distance, so the onset is not quantised to the tick.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

namespace coverbal::perform {

struct StrokeOnsetCriterion {
  double radius_m = 0.01;       // "within 1 cm of the stroke start"
  double window_after_s = 0.5;  // later than T_p + this: missed
};

struct StrokeOnsetMeasurement {
  std::optional<double> onset_s;  // plan time; nullopt: missed
  bool inside_at_search_start = false;
  double closest_m = 0.0;  // closest approach to p* within the search (m)
  double closest_at_s = 0.0;
};

// t_s: sample times (plan time, increasing); p_W: the wrist at those times.
StrokeOnsetMeasurement measureStrokeOnset(const std::vector<double>& t_s,
                                          const std::vector<Eigen::Vector3d>& p_W,
                                          const Eigen::Vector3d& p_star_W, double search_from_s,
                                          double planned_onset_s,
                                          const StrokeOnsetCriterion& criterion = {});

// The timing of the executed preparation, independent of static position errors (the plant's
// PD drives sag under gravity by design, a centimetre or two at the wrist): the shift Δ (s) that
// best aligns the actual wrist velocity with the planned one, least squares over the samples in
// [from_s, to_s], shifts in whole samples within ±max_shift_s refined by a parabola through the
// three best. Positive: the robot is late. Velocities are central differences of the positions;
// pairs where either position is NaN (the plan does not command the arm) are skipped. nullopt
// when the window holds too few samples, the planned wrist does not move in it, or the best
// shift lies on the edge of the range (the actual path does not follow the plan's).
// t_s: uniform sample times; p_act_W, p_plan_W: positions at those times (plan in executed time).
std::optional<double> velocityAlignmentLag(const std::vector<double>& t_s,
                                           const std::vector<Eigen::Vector3d>& p_act_W,
                                           const std::vector<Eigen::Vector3d>& p_plan_W,
                                           double from_s, double to_s, double max_shift_s = 0.4);

}  // namespace coverbal::perform
