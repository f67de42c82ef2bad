#include "target/app/target_options.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>

namespace coverbal::target {
namespace {

bool parseNumber(const std::string& text, double* out) {
  if (text.empty()) return false;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (errno != 0 || *end != '\0' || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

bool parseInt(const std::string& text, long lo, long hi, long* out) {
  if (text.empty()) return false;
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (errno != 0 || *end != '\0' || v < lo || v > hi) return false;
  *out = v;
  return true;
}

}  // namespace

std::string targetUsage() {
  return R"(usage: coverbal-target [options]

The robot PC side of Coverbal: receives task-space frames over DDS, runs the real-time loop
(interpolation, IK, limits, safety supervisor) and drives the joints over CAN (CiA 402), or
emulated drives. Stops safely on SIGINT/SIGTERM: the arms decelerate and hold, then every drive
gets a quick stop.

options:
  --urdf FILE         robot description (default: the shipped reference robot)
  --hardware FILE     hardware file: CAN buses, node ids, encoder scaling, rates
                      (default: the shipped reference hardware file)
  --virtual-can       virtual CAN buses with emulated CiA 402 drives instead of SocketCAN
                      (no hardware needed)
  --sim               run against the Simbody plant in real time (emulated CiA 402 drives
                      on virtual CAN inside the simulation; builds with COVERBAL_BUILD_SIM)
  --dds PROFILE       Cyclone DDS XML profile, or several separated by commas, e.g.
                      network.xml,secure.xml (default: $CYCLONEDDS_URI if set, else the
                      shipped loopback profile; network.xml for host + robot PC)
  --domain N          DDS domain id 0..232 (default: $COVERBAL_DDS_DOMAIN, else 0)
  --partition NAME    this robot's DDS partition (default: $COVERBAL_DDS_PARTITION, else coverbal)
  --rate HZ           control rate (default: the hardware file's control_rate_hz)
  --priority N        SCHED_FIFO priority of the RT thread 1..99, 0: normal scheduling
                      (default 80; refused without CAP_SYS_NICE: a warning, and it runs anyway)
  --cpu N             pin the RT thread to CPU N
  --no-mlock          do not lock memory (mlockall)
  --boot-timeout S    drives must be enabled within S seconds (default 15)
  --run-for S         stop by itself after S seconds (default: until SIGINT/SIGTERM)
  --quiet             no state-change lines on stdout
  --help              this text

exit codes: 0 stopped safely, 1 runtime failure (CAN, drives, DDS), 2 usage or configuration error
)";
}

ParseResult parseTargetOptions(const std::vector<std::string>& args) {
  ParseResult r;
  TargetOptions& o = r.options;
  bool virtual_can = false, sim = false;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&](std::string* out) {
      if (i + 1 >= args.size() || args[i + 1].empty()) {
        r.error = a + ": expected a value";
        return false;
      }
      *out = args[++i];
      return true;
    };
    std::string v;
    long n = 0;
    double d = 0.0;
    if (a == "--help" || a == "-h") {
      o.help = true;
    } else if (a == "--urdf") {
      if (!value(&o.urdf_path)) return r;
    } else if (a == "--hardware") {
      if (!value(&o.hardware_path)) return r;
    } else if (a == "--dds") {
      if (!value(&o.dds_profile)) return r;
    } else if (a == "--partition") {
      if (!value(&o.partition)) return r;
    } else if (a == "--virtual-can") {
      virtual_can = true;
    } else if (a == "--sim") {
      sim = true;
    } else if (a == "--no-mlock") {
      o.lock_memory = false;
    } else if (a == "--quiet") {
      o.quiet = true;
    } else if (a == "--domain") {
      if (!value(&v)) return r;
      if (!parseInt(v, 0, 232, &n)) {
        r.error = "--domain '" + v + "': expected a DDS domain id 0..232";
        return r;
      }
      o.dds_domain = static_cast<std::uint32_t>(n);
    } else if (a == "--rate") {
      if (!value(&v)) return r;
      if (!parseNumber(v, &d) || !(d >= 10.0 && d <= 20000.0)) {
        r.error = "--rate '" + v + "': expected a control rate in Hz, 10..20000";
        return r;
      }
      o.rate_hz = d;
    } else if (a == "--priority") {
      if (!value(&v)) return r;
      if (!parseInt(v, 0, 99, &n)) {
        r.error = "--priority '" + v + "': expected 0 (normal scheduling) or 1..99 (SCHED_FIFO)";
        return r;
      }
      o.priority = static_cast<int>(n);
    } else if (a == "--cpu") {
      if (!value(&v)) return r;
      if (!parseInt(v, 0, 4095, &n)) {
        r.error = "--cpu '" + v + "': expected a CPU number";
        return r;
      }
      o.cpu = static_cast<int>(n);
    } else if (a == "--boot-timeout") {
      if (!value(&v)) return r;
      if (!parseNumber(v, &d) || !(d > 0.0 && d <= 600.0)) {
        r.error = "--boot-timeout '" + v + "': expected seconds, 0..600";
        return r;
      }
      o.boot_timeout_s = d;
    } else if (a == "--run-for") {
      if (!value(&v)) return r;
      if (!parseNumber(v, &d) || !(d > 0.0)) {
        r.error = "--run-for '" + v + "': expected seconds > 0";
        return r;
      }
      o.run_for_s = d;
    } else {
      r.error = "unknown option '" + a + "'";
      return r;
    }
  }
  if (virtual_can && sim) {
    r.error = "--virtual-can and --sim exclude each other (the sim has its own emulated drives)";
    return r;
  }
  o.drives = sim ? DriveMode::kSim : virtual_can ? DriveMode::kVirtualCan : DriveMode::kSocketCan;
  return r;
}

}  // namespace coverbal::target
