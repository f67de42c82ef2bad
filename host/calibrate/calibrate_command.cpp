// `coverbal calibrate`: measures the forward model's figures on a robot and writes its
// calibration file (host/calibrate/calibrate.hpp).
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "host/calibrate/calibrate.hpp"
#include "host/calibrate/calibration_lookup.hpp"
#include "host/cli/commands.hpp"
#include "shared/config/hardware_config.hpp"

namespace coverbal::cli {

namespace {

void calibrateUsage(std::FILE* out) {
  std::fprintf(
      out,
      "usage: coverbal calibrate [options]\n"
      "Performs a fixed set of test moves (postures prepared from rest, strokes entered at speed,\n"
      "both arms) on the robot and measures what the forward model needs: the servo lag of the\n"
      "executed wrist behind its commands and the rest-arrival allowance. Writes the calibration\n"
      "file that perform, plan and study read. By default on the simulated robot; --target on a\n"
      "running coverbal-target (the real robot, or coverbal-target --sim / --virtual-can).\n\n"
      "options:\n"
      "  --out FILE             calibration file (default: with --target the robot's own,\n"
      "                         X.calibration.json beside its hardware file; with --sim-config\n"
      "                         P.json, P.<robot>.calibration.json beside it; else\n"
      "                         X.sim.calibration.json beside the hardware file)\n"
      "  --urdf FILE --hardware FILE   robot description (default: the reference body)\n"
      "  --sim-config FILE      the simulated plant (default sim/config/default_sim.json)\n"
      "  --passes N             measure, refine, validate (default 3)\n"
      "  --keep-runs DIR        keep every test run's output folder under DIR\n"
      "  --moves FILE           the test moves (default host/calibrate/data/calibration.murml)\n"
      "  --voice NAME           espeak-ng voice of the test utterances (default en)\n"
      "  --target               calibrate a running coverbal-target over DDS; with --target:\n"
      "%s"
      "  --quiet                no progress on stderr\n"
      "exit codes: 0 calibrated, 1 the job failed (bad input, target unreachable, too few\n"
      "strokes measured), 2 usage\n",
      perform::kTargetOptionsHelp);
}

}  // namespace

int runCalibrate(const std::vector<std::string>& args) {
  calibrate::CalibrateOptions o;
  std::string out_path;
  bool quiet = false;
  try {
    for (std::size_t i = 0; i < args.size(); ++i) {
      const std::string& a = args[i];
      auto next = [&]() -> const std::string& {
        if (i + 1 >= args.size()) throw std::invalid_argument("option " + a + " needs a value");
        return args[++i];
      };
      if (a == "--help" || a == "-h") {
        calibrateUsage(stdout);
        return 0;
      } else if (a == "--out") {
        out_path = next();
      } else if (a == "--urdf") {
        o.urdf_path = next();
      } else if (a == "--hardware") {
        o.hardware_path = next();
      } else if (a == "--sim-config") {
        o.sim_config_path = next();
      } else if (a == "--passes") {
        const double n = perform::parseNumberArg(a, next());
        if (n < 2 || n > 10 || n != static_cast<int>(n))
          throw std::invalid_argument("--passes takes 2..10");
        o.passes = static_cast<int>(n);
      } else if (a == "--keep-runs") {
        o.work_dir = next();
      } else if (a == "--moves") {
        o.moves_path = next();
      } else if (a == "--voice") {
        o.voice.name = next();
      } else if (a == "--quiet") {
        quiet = true;
      } else if (a == "--target") {
        o.on_target = true;
      } else if (perform::parseTargetOption(args, i, o.target)) {
      } else {
        throw std::invalid_argument("unknown option or argument " + a);
      }
    }
    if (o.on_target && !o.sim_config_path.empty())
      throw std::invalid_argument("--sim-config is for the simulated robot, not with --target");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "coverbal calibrate: %s\n\n", e.what());
    calibrateUsage(stderr);
    return 2;
  }
  try {
    calibrate::LogFn log;
    if (!quiet)
      log = [](const std::string& line) {
        std::fprintf(stderr, "%s\n", line.c_str());
        std::fflush(stderr);
      };
    const calibrate::CalibrateResult r = calibrate::calibrate(o, log);
    for (const auto& w : r.robot_warnings) std::fprintf(stderr, "%s\n", w.c_str());
    for (const auto& w : r.warnings) std::fprintf(stderr, "%s\n", w.c_str());
    if (out_path.empty())
      out_path = calibrate::calibrationPathFor(
          o.on_target ? std::string() : o.sim_config_path,
          o.hardware_path.empty() ? config::referenceHardwarePath() : o.hardware_path,
          r.calibration.robot, o.on_target);
    scheduler::writeCalibration(out_path, r.calibration);
    std::fputs(calibrate::calibrationReport(r).c_str(), stdout);
    std::printf("wrote %s\n", out_path.c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "coverbal calibrate: %s\n", e.what());
    return 1;
  }
}

}  // namespace coverbal::cli
