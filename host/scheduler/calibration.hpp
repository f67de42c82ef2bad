// A robot's calibration file: what `coverbal calibrate` measured of the executed motion that the
// forward model (forward_model.hpp) needs and the URDF and hardware file cannot say: the lag of
// the executed wrist behind its commands where a preparation flows into a moving stroke, and how
// much earlier than that lagged command the wrist enters the onset radius where a preparation
// comes to rest. Measured on the robot it was made for (a coverbal-target, or the simulated plant
// with a given sim config); `perform`, `plan` and `study` read it from beside the hardware file
// (defaultCalibrationPath) or from --calibration. Configure-time host code: throws
// CalibrationError naming file:line:col.
#pragma once

#include <stdexcept>
#include <string>

#include "host/scheduler/forward_model.hpp"
#include "host/scheduler/servo_model.hpp"

namespace coverbal::scheduler {

class CalibrationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// One class of arrival as measured: the executed stroke onset minus the planned one (s) over the
// calibration's test moves, with the command lead the pass planned them with.
struct ArrivalFigures {
  int samples = 0;
  double median_s = 0.0, min_s = 0.0, max_s = 0.0;
};

struct ForwardCalibration {
  std::string source;  // the file it was read from (empty: not from a file)
  // What it was measured on. `robot` is the URDF's robot name; `plant` names the executing
  // robot: "sim " + the sim config's one-line description for the simulated plant, "target " +
  // the DDS partition for a coverbal-target. A calibration is for that robot and plant only.
  std::string robot, plant, urdf_path, hardware_path;
  std::string measured_at_utc;  // ISO 8601
  // The forward model's figures (ForwardModelConfig's fields of the same names, s).
  double servo_lag_s = 0.0;
  double rest_arrival_early_s = 0.0;
  // The identified response of the executed wrist to its commands, and its free-run residual
  // over the runs it was fitted on (m).
  ServoModel servo;
  double servo_fit_rms_m = 0.0;
  double entry_bias_moving_s = 0.0, entry_bias_rest_s = 0.0;  // ForwardModelConfig's
  // How they were found: the raw arrivals (pass 1, planned with no lead) and the residual stroke
  // onset errors of the last pass, planned with the figures above.
  ArrivalFigures moving_raw, rest_raw, moving_residual, rest_residual;
  int passes = 0;
  int within_bound = 0, strokes = 0;  // last pass: strokes within ±20 ms of their affiliate
};

// The robot's own calibration (measured on it, a coverbal-target): beside its hardware file,
// "X.hardware.json" → "X.calibration.json" (any other name: ".calibration.json" appended).
std::string defaultCalibrationPath(const std::string& hardware_path);
// The calibration of the robot's body on the simulated default plant, beside the hardware file
// too but never in the robot's own file: "X.sim.calibration.json".
std::string simCalibrationPath(const std::string& hardware_path);

ForwardCalibration loadCalibration(const std::string& path);
ForwardCalibration parseCalibration(const std::string& json_text, const std::string& source_name);
std::string calibrationJson(const ForwardCalibration& c);
// Writes the file (whole, then renamed over any old one). Throws CalibrationError.
void writeCalibration(const std::string& path, const ForwardCalibration& c);

// Copies the measured figures into the forward model's configuration.
void applyCalibration(const ForwardCalibration& c, ForwardModelConfig& config);

}  // namespace coverbal::scheduler
