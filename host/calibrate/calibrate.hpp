// `coverbal calibrate`: measures on a robot what the forward model needs and the URDF and
// hardware file cannot say (host/scheduler/calibration.hpp), by performing a fixed set of test
// moves (host/calibrate/data/calibration.murml: postures prepared from rest, strokes entered at
// speed, both arms, over the workspace; no example and nothing of the study) on it and measuring
// each stroke onset exactly as `coverbal perform` does:
//
//   pass 1   planned with no command lead and no rest allowance: each stroke's executed onset
//            minus its planned onset is the raw arrival delay; the median over the moving
//            arrivals is the servo lag, lag minus the median over the rest arrivals the rest
//            allowance;
//            From its traces (command against executed wrist) the robot's response model is
//            identified (scheduler::ServoModel), with which the planner predicts each stroke's
//            executed onset on its own motion;
//   pass k   planned with the model: the residual errors' medians, per kind of arrival, are
//            what the executed onset does beyond the model (its entry bias); the last pass
//            only validates, and its residuals are what the file reports. Without a model (too
//            little motion to identify one) the passes refine the constant lag and allowance.
//
// On the simulated plant (a given sim config) or a running coverbal-target (DDS), with the same
// measurement. Configure-time host code; throws scheduler::CalibrationError.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "host/perform/target_performer.hpp"
#include "host/scheduler/calibration.hpp"
#include "host/speech/espeak_synthesizer.hpp"

namespace coverbal::calibrate {

struct CalibrateOptions {
  std::string urdf_path, hardware_path;  // empty: the reference robot
  std::string sim_config_path;           // the simulated plant's config (empty: the default)
  bool on_target = false;                // on a running coverbal-target instead of the sim
  perform::TargetOptions target;
  std::string moves_path;  // the test moves (empty: host/calibrate/data/calibration.murml)
  std::string work_dir;    // each run's output folder goes here (empty: a temporary folder)
  int passes = 3;          // >= 2: measure, refine (each pass between), validate (the last)
  speech::EspeakVoice voice;
};

struct CalibrationStroke {
  int pass = 0;  // 1-based
  std::size_t utterance = 0;
  std::string gesture;
  bool arrives_at_rest = false;
  double command_lead_s = 0.0, rest_allowance_s = 0.0;  // what the pass planned with
  std::optional<double> error_s;                        // executed − planned onset; none: missed
};

struct CalibrateResult {
  scheduler::ForwardCalibration calibration;
  std::vector<CalibrationStroke> strokes;
  std::vector<std::string> warnings;
  // What loading the body warned of (model::RobotModel::warnings(): approximated collision
  // geometry, no self-collision capsules), apart from warnings: coverbal calibrate prints them;
  // a caller that loads the body itself too (perform) has its own copy to show.
  std::vector<std::string> robot_warnings;
};

// The test moves shipped with the source tree.
std::string defaultMovesPath();
// The name a calibration gives the plant it was measured on (ForwardCalibration::plant).
std::string simPlantName(const std::string& sim_config_path);
std::string targetPlantName(const perform::TargetOptions& target);

using LogFn = std::function<void(const std::string&)>;
CalibrateResult calibrate(const CalibrateOptions& options, const LogFn& log = {});

// A text report of a calibration: the figures, and every stroke of every pass.
std::string calibrationReport(const CalibrateResult& r);

}  // namespace coverbal::calibrate
