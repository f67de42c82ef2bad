// The sim-in-loop trace (sim/trace/trace_writer.hpp's CSV) read back as the time series the
// perform measurements and plots need: reference and actual wrist positions, the supervisor
// state, and where the joint limiter changed the IK's request. Configure-time host code.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace coverbal::perform {

struct SupervisorEvent {
  double t_s = 0.0;  // sim time of the tick at which the state was first reported
  std::string from, to;
};

// A stretch of consecutive ticks in which the commanded joints differ from the IK's targets
// (the target's joint limiter cut position, velocity or acceleration).
struct LimitEpisode {
  double t_begin_s = 0.0, t_end_s = 0.0;  // sim time, first and last limited tick
  std::int64_t ticks = 0;
  std::string joint;  // the joint with the largest |cmd − ik| in the stretch
  double max_difference_rad = 0.0;
};

struct TraceSeries {
  std::int64_t control_period_ns = 0;
  // One entry per row. t_s is the tick's start; the actual (plant) values of a row are those at
  // the end of its control period, t_s + period (the harness records after stepping the plant).
  std::vector<double> t_s;
  std::vector<char> ref_valid;
  std::array<std::vector<char>, 2> ref_active;          // by model::Side (0 left, 1 right)
  std::array<std::vector<Eigen::Vector3d>, 2> p_ref_W;  // the frame the controller tracked, m
  std::array<std::vector<Eigen::Vector3d>, 2> p_act_W;  // FK of the plant's joints, m
  std::vector<int> drive_return;
  std::vector<SupervisorEvent> supervisor_events;  // transitions, in order (first: "" → initial)
  std::vector<LimitEpisode> limit_episodes;
  std::int64_t limited_ticks = 0;
  // The actual (plant) position of each joint asked for (readTraceSeries' actual_joints), rad,
  // one entry per row.
  std::map<std::string, std::vector<double>> q_act;

  double actualTime(std::size_t row) const {
    return t_s[row] + 1e-9 * static_cast<double>(control_period_ns);
  }
};

// Reads a trace file. `limit_tolerance_rad`: |cmd − ik| above this counts as limited. Throws
// std::runtime_error naming file:line for a malformed trace.
// slewed_joints: joints whose command the limiter slews to a step target by design (the hands'
// presets: a hand shape change is a jump the limiter turns into a braked approach); their
// |ik - cmd| is not counted as a limit.
// actual_joints: joints whose actual position (column act_<name>) goes into q_act.
TraceSeries readTraceSeries(const std::string& path, double limit_tolerance_rad = 1e-6,
                            const std::vector<std::string>& slewed_joints = {},
                            const std::vector<std::string>& actual_joints = {});

}  // namespace coverbal::perform
