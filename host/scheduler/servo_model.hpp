// The executed robot's response to its wrist commands, as a discrete-time linear model identified
// from a calibration run (coverbal calibrate): each wrist coordinate y (W, m) follows its command
// x through the same ARX filter
//
//   y[k] = sum_{i=1..na} a_i y[k-i] + sum_{j=0..nb-1} b_j x[k-d-j],   sum a + sum b = 1,
//
// sampled every dt_s, with a pure delay of d samples. The unit steady-state gain is built in (a
// held command is reached: the drives' integral action removes the gravity sag). It stands for
// everything between a frame and the arm: the target's interpolation and IK, the SYNC latency,
// the servo loops and the arm's inertia; the forward model predicts with it where the executed
// wrist enters a stroke start's onset radius, which a constant lag cannot (a servo lags a ramp by
// a constant, but leads its lagged command where the command decelerates into a stop).
// Configure-time host code.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace coverbal::scheduler {

struct ServoModel {
  double dt_s = 0.005;
  int delay_samples = 0;
  std::vector<double> a;  // a_1 .. a_na
  std::vector<double> b;  // b_0 .. b_{nb-1}
  bool valid() const { return !b.empty(); }
};

// One stretch of a trace for identification: command and executed wrist (W, m) sampled at t_s
// (strictly increasing, spacing near the model's dt; resampled by fitServoModel).
struct ServoSegment {
  std::vector<double> t_s;
  std::vector<Eigen::Vector3d> command_W, actual_W;
};

struct ServoFit {
  ServoModel model;
  // Free-run simulation against the executed wrist over the segments, on the per-sample
  // increments (m per dt): the fit's own measure.
  double rms_m = 0.0;
  std::size_t samples = 0;
};

// Least-squares fit (the unit-gain constraint eliminated) for every delay in [0, max_delay_s],
// keeping the one whose free-run simulation matches the segments best. Throws
// std::invalid_argument when the segments hold too little motion to identify anything.
ServoFit fitServoModel(std::span<const ServoSegment> segments, int na = 2, int nb = 3,
                       double dt_s = 0.005, double max_delay_s = 0.15);

// Free-run response to a command sampled at the model's dt (x[0] the first sample), from the
// steady state at x[0]. Writes y (same size).
void simulateServo(const ServoModel& m, std::span<const Eigen::Vector3d> x,
                   std::vector<Eigen::Vector3d>& y);
// The same response recomputed from sample `from` on, after x changed there: y (x.size()
// samples, the response to the old x) keeps its samples before `from`, which the recursion
// continues from.
void resimulateServo(const ServoModel& m, std::span<const Eigen::Vector3d> x,
                     std::vector<Eigen::Vector3d>& y, std::size_t from);

// The first time (s, from t0_s = the time of x[0]) after from_s at which the simulated response
// to x comes within radius_m of p_W, interpolated between samples; nullopt if it never does.
std::optional<double> predictedEntry(const ServoModel& m, std::span<const Eigen::Vector3d> x,
                                     double t0_s, double from_s, const Eigen::Vector3d& p_W,
                                     double radius_m);

// Whether the model is usable: finite coefficients, a delay >= 0, a stable response (its free
// run to a unit step settles at 1).
bool servoModelUsable(const ServoModel& m);

}  // namespace coverbal::scheduler
