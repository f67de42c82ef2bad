// Which calibration a run uses. A calibration is for one robot (the URDF's name) and one plant
// (ForwardCalibration::plant): a plant variant's sits beside its sim config, a robot's beside its
// hardware file (calibrationPathFor). `perform`, `plan` and `study` take
// --calibration FILE (that one), --calibration none (uncalibrated: no lag, no rest allowance) or
// nothing: the first candidate measured on this robot and plant.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "host/calibrate/calibrate.hpp"
#include "host/scheduler/calibration.hpp"

namespace coverbal::calibrate {

// Where a calibration of `robot` (the URDF's name) is written and looked for: measured on a
// coverbal-target, the robot's own file beside its hardware file (scheduler::
// defaultCalibrationPath); on a simulated plant given as a sim config, beside that config
// ("P.json" → "P.<robot>.calibration.json"); on the default simulated plant, beside the
// hardware file as "X.sim.calibration.json". A sim calibration never overwrites a robot's own.
std::string calibrationPathFor(const std::string& sim_config_path, const std::string& hardware_path,
                               const std::string& robot, bool on_target);

struct CalibrationRequest {
  std::string explicit_path;             // --calibration: a file, "none", or empty (look for one)
  std::string urdf_path, hardware_path;  // empty: the reference robot
  std::string sim_config_path;           // the sim run's plant (empty: the default plant)
  bool on_target = false;                // a coverbal-target: any "target" calibration fits
  perform::TargetOptions target;
  // A sim run with no calibration of its plant calibrates it now (writing the file where
  // `coverbal calibrate` would) instead of running uncalibrated.
  bool calibrate_if_missing = true;
};

struct CalibrationChoice {
  std::optional<scheduler::ForwardCalibration> calibration;  // none: uncalibrated
  std::vector<std::string> notes;  // what was used and why (for stderr and the summary)
};

// Throws CalibrationError for an explicit file that cannot be read or was measured on another
// robot, and what calibrate() throws.
CalibrationChoice chooseCalibration(const CalibrationRequest& request, const LogFn& log = {});

// Applies the choice to a forward model configuration (uncalibrated: zero lag and allowance).
void applyChoice(const CalibrationChoice& choice, scheduler::ForwardModelConfig& config);

}  // namespace coverbal::calibrate
