#include "host/calibrate/calibration_lookup.hpp"

#include <filesystem>

#include "shared/config/hardware_config.hpp"

namespace coverbal::calibrate {

namespace fs = std::filesystem;

std::string calibrationPathFor(const std::string& sim_config_path, const std::string& hardware_path,
                               const std::string& robot, bool on_target) {
  if (on_target) return scheduler::defaultCalibrationPath(hardware_path);
  if (!sim_config_path.empty()) {
    const fs::path p(sim_config_path);
    return (p.parent_path() / (p.stem().string() + "." + robot + ".calibration.json")).string();
  }
  return scheduler::simCalibrationPath(hardware_path);
}

namespace {

bool plantFits(const scheduler::ForwardCalibration& c, const std::string& plant, bool on_target) {
  if (on_target) return c.plant.rfind("target", 0) == 0;
  return c.plant == plant;
}

}  // namespace

CalibrationChoice chooseCalibration(const CalibrationRequest& rq, const LogFn& log) {
  CalibrationChoice out;
  if (rq.explicit_path == "none") {
    out.notes.push_back("calibration: none (uncalibrated: no servo lag, no rest allowance)");
    return out;
  }
  const std::string urdf = rq.urdf_path.empty() ? config::referenceUrdfPath() : rq.urdf_path;
  const std::string hardware =
      rq.hardware_path.empty() ? config::referenceHardwarePath() : rq.hardware_path;
  const std::string robot = config::loadRobot(urdf, config::loadHardwareConfig(hardware)).name();
  const std::string plant =
      rq.on_target ? targetPlantName(rq.target) : simPlantName(rq.sim_config_path);
  if (!rq.explicit_path.empty()) {
    scheduler::ForwardCalibration c = scheduler::loadCalibration(rq.explicit_path);
    if (c.robot != robot)
      throw scheduler::CalibrationError(rq.explicit_path + ": error: calibrated on robot '" +
                                        c.robot + "', this run's robot is '" + robot +
                                        "' (run coverbal calibrate for it)");
    if (!plantFits(c, plant, rq.on_target))
      out.notes.push_back("warning: " + rq.explicit_path +
                          " was measured on another plant than this run's; its figures may "
                          "not hold here");
    out.notes.push_back("calibration: " + rq.explicit_path);
    out.calibration = std::move(c);
    return out;
  }
  std::vector<std::string> candidates = {
      calibrationPathFor(rq.sim_config_path, hardware, robot, rq.on_target)};
  // A sim config whose parameters are the default plant's is that plant.
  if (!rq.on_target && !rq.sim_config_path.empty())
    candidates.push_back(scheduler::simCalibrationPath(hardware));
  for (const auto& path : candidates) {
    std::error_code ec;
    if (!fs::exists(path, ec)) continue;
    scheduler::ForwardCalibration c;
    try {
      c = scheduler::loadCalibration(path);
    } catch (const scheduler::CalibrationError& e) {
      out.notes.push_back(std::string("warning: ") + e.what() + " (ignored)");
      continue;
    }
    if (c.robot != robot || !plantFits(c, plant, rq.on_target)) continue;
    out.notes.push_back("calibration: " + path);
    out.calibration = std::move(c);
    return out;
  }
  if (rq.on_target || !rq.calibrate_if_missing) {
    out.notes.push_back("warning: no calibration of robot '" + robot + "' on this " +
                        (rq.on_target ? "target" : "plant") + " (looked for " + candidates.front() +
                        "): the forward model runs uncalibrated; run coverbal calibrate" +
                        (rq.on_target ? " --target" : "") + " first");
    return out;
  }
  // The simulated plant is at hand and deterministic: calibrate it now, once.
  const std::string path = calibrationPathFor(rq.sim_config_path, hardware, robot, false);
  if (log) log("calibrate: no calibration of this robot on this plant; calibrating it now");
  CalibrateOptions co;
  co.urdf_path = rq.urdf_path;
  co.hardware_path = rq.hardware_path;
  co.sim_config_path = rq.sim_config_path;
  CalibrateResult r = calibrate(co, log);
  for (auto& w : r.warnings) out.notes.push_back(std::move(w));
  try {
    scheduler::writeCalibration(path, r.calibration);
    out.notes.push_back("calibration: measured now on this plant and written to " + path);
  } catch (const scheduler::CalibrationError& e) {
    out.notes.push_back(
        "calibration: measured now on this plant (not stored: " + std::string(e.what()) + ")");
  }
  out.calibration = std::move(r.calibration);
  return out;
}

void applyChoice(const CalibrationChoice& choice, scheduler::ForwardModelConfig& config) {
  if (choice.calibration) {
    scheduler::applyCalibration(*choice.calibration, config);
  } else {
    config.servo_lag_s = 0.0;
    config.rest_arrival_early_s = 0.0;
    config.servo = scheduler::ServoModel{};
    config.entry_bias_moving_s = config.entry_bias_rest_s = 0.0;
  }
}

}  // namespace coverbal::calibrate
