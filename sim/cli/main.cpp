// coverbal-sim: runs the control loop, the emulated CiA 402 drives on virtual CAN and the Simbody
// plant in lock-step for a reference motion or a frame file, and writes the trace.
// Exit codes: 0 success, 1 the run failed (bad input, I/O error), 2 usage error.
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <memory>
#include <string>
#include <vector>

#include "sim/controllers/stand_in_controller.hpp"
#include "sim/controllers/target_sim_controller.hpp"
#include "sim/harness/sim_harness.hpp"

namespace {

using namespace coverbal;

constexpr const char* kUsage =
    "usage: coverbal-sim [options]\n"
    "  --reference hold|step|circle  built-in reference motion of the wrists (default circle)\n"
    "  --frames FILE.csv             reference frames from a CSV (a coverbal-sim trace replays)\n"
    "  --frame-rate HZ               rate of the built-in reference's frames (default 50)\n"
    "  --duration S                  simulated seconds (default 5; 0: until Ctrl-C)\n"
    "  --realtime                    pace the run to the wall clock (real time)\n"
    "  --trace FILE.csv              trace output (default sim_trace.csv; '-' for none)\n"
    "  --urdf FILE                   robot description (default: the reference robot)\n"
    "  --hardware FILE               hardware file (default: the reference robot's)\n"
    "  --config FILE                 sim config (default sim/config/default_sim.json)\n"
    "  --backend cia402|direct       drives over virtual CAN (default) or the direct bridge\n"
    "  --fault T:JOINT               the drive of JOINT faults at T s of sim time (repeatable)\n"
    "  --controller target|stand-in  the target's RT controller (default) or the sim's stand-in\n"
    "  --quiet                       no progress\n";

std::atomic<bool> g_stop{false};
extern "C" void onSignal(int) {
  g_stop.store(true);
}

int usage(const std::string& why) {
  std::fprintf(stderr, "coverbal-sim: %s\n%s", why.c_str(), kUsage);
  return 2;
}

bool number(const std::string& s, double& out) {
  char* end = nullptr;
  out = std::strtod(s.c_str(), &end);
  return !s.empty() && end && *end == '\0' && std::isfinite(out);
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  sim::SimSetup setup;
  setup.urdf_path = config::referenceUrdfPath();
  setup.hardware_path = config::referenceHardwarePath();
  std::string config_path = sim::defaultSimConfigPath();
  std::string frames_path, trace_path = "sim_trace.csv";
  sim::ReferenceMotion::Kind kind = sim::ReferenceMotion::Kind::kCircle;
  double duration_s = 5.0, frame_rate_hz = 50.0;
  bool quiet = false, stand_in = false, realtime = false;
  std::vector<std::pair<double, std::string>> faults;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "-h" || a == "--help") {
      std::fputs(kUsage, stdout);
      return 0;
    }
    if (a == "--quiet") {
      quiet = true;
      continue;
    }
    if (a == "--realtime") {
      realtime = true;
      continue;
    }
    if (a.rfind("--", 0) != 0) return usage("unexpected argument '" + a + "'");
    if (i + 1 >= args.size()) return usage("option " + a + " needs a value");
    const std::string v = args[++i];
    if (a == "--reference") {
      if (!sim::parseReferenceKind(v, kind))
        return usage("--reference: expected hold, step or circle, got '" + v + "'");
    } else if (a == "--frames") {
      frames_path = v;
    } else if (a == "--frame-rate") {
      if (!number(v, frame_rate_hz) || frame_rate_hz <= 0.0)
        return usage("--frame-rate: expected a positive number");
    } else if (a == "--duration") {
      if (!number(v, duration_s) || duration_s < 0.0 || duration_s > 86400.0)
        return usage("--duration: expected seconds in [0, 86400] (0: until Ctrl-C)");
    } else if (a == "--trace") {
      trace_path = v == "-" ? "" : v;
    } else if (a == "--urdf") {
      setup.urdf_path = v;
    } else if (a == "--hardware") {
      setup.hardware_path = v;
    } else if (a == "--config") {
      config_path = v;
    } else if (a == "--backend") {
      if (v == "cia402")
        setup.backend = sim::DriveBackend::kCia402;
      else if (v == "direct")
        setup.backend = sim::DriveBackend::kDirect;
      else
        return usage("--backend: expected cia402 or direct, got '" + v + "'");
    } else if (a == "--controller") {
      if (v == "target")
        stand_in = false;
      else if (v == "stand-in")
        stand_in = true;
      else
        return usage("--controller: expected target or stand-in, got '" + v + "'");
    } else if (a == "--fault") {
      const auto colon = v.find(':');
      double t = 0.0;
      if (colon == std::string::npos || !number(v.substr(0, colon), t) || t < 0.0)
        return usage("--fault: expected T:JOINT (seconds, joint name), got '" + v + "'");
      faults.emplace_back(t, v.substr(colon + 1));
    } else {
      return usage("unknown option '" + a + "'");
    }
  }

  try {
    setup.config = sim::loadSimConfig(config_path);
    sim::SimHarness harness(setup);
    sim::SimRunOptions options;
    options.duration_s = duration_s;
    options.trace_path = trace_path;
    options.realtime = realtime;
    options.stop = &g_stop;
    std::signal(SIGINT, onSignal);
    std::signal(SIGTERM, onSignal);
    for (const auto& [t, name] : faults) {
      const int j = harness.model().jointIndex(name);
      if (j < 0) return usage("--fault: no joint named '" + name + "' in " + setup.urdf_path);
      options.faults.push_back({t, j, 0x5530});
    }
    sim::ReferenceMotion motion;
    motion.kind = kind;
    for (int s = 0; s < 2; ++s) {
      const model::ArmChain& c = harness.model().arm(static_cast<model::Side>(s));
      model::ArmJoints q;
      for (int i = 0; i < model::kArmDof; ++i)
        q[i] = harness.initialPose()[static_cast<std::size_t>(c.joint_index[i])];
      model::ArmData d;
      model::forwardKinematics(c, q, d);
      (s == 0 ? motion.p_W_rest_left : motion.p_W_rest_right) = d.X_WT.translation();
      (s == 0 ? motion.R_W_rest_left : motion.R_W_rest_right) = Eigen::Quaterniond(d.X_WT.linear());
    }
    std::unique_ptr<sim::FrameSource> frames;
    if (frames_path.empty())
      // Open-ended runs get an hour of reference; the robot holds once it has run out.
      frames =
          sim::makeReferenceSource(motion, frame_rate_hz, duration_s > 0.0 ? duration_s : 3600.0);
    else
      frames = std::make_unique<sim::CsvFrameSource>(frames_path);
    std::unique_ptr<sim::SimController> controller;
    if (stand_in)
      controller = std::make_unique<sim::StandInController>(harness.model(), harness.hardware(),
                                                            harness.drives(), harness.initialPose(),
                                                            options.epoch_s);
    else
      controller = std::make_unique<sim::TargetSimController>(harness.model(), harness.hardware(),
                                                              harness.drives(), options.epoch_s);
    if (!quiet) {
      options.progress = [](const sim::SimProgress& p) {
        const double rtf = p.wall_time_s > 0.0 ? p.sim_time_s / p.wall_time_s : 0.0;
        if (p.duration_s > 0.0)
          std::fprintf(stderr, "\rcoverbal-sim: t = %.1f / %.1f s (%3.0f%%), %.1fx real time",
                       p.sim_time_s, p.duration_s, 100.0 * p.sim_time_s / p.duration_s, rtf);
        else
          std::fprintf(stderr, "\rcoverbal-sim: t = %.1f s, %.1fx real time (Ctrl-C ends)",
                       p.sim_time_s, rtf);
        std::fflush(stderr);
      };
    }
    for (const auto& w : harness.model().warnings())
      std::fprintf(stderr, "coverbal-sim: %s\n", w.c_str());
    for (const auto& n : harness.rig().plant().notes())
      std::fprintf(stderr, "coverbal-sim: note: %s\n", n.c_str());
    const sim::SimRunResult r = harness.run(*controller, *frames, options);
    if (!quiet) std::fputc('\n', stderr);
    std::printf("simulated %.3f s (%lld ticks) in %.2f s wall: %.1fx real time%s\n", r.sim_time_s,
                static_cast<long long>(r.ticks), r.wall_time_s, r.realtime_factor,
                r.stopped ? " (stopped)" : "");
    if (realtime)
      std::printf("realtime pacing: %lld ticks started more than a period late\n",
                  static_cast<long long>(r.late_ticks));
    std::printf("controller: %s\n", controller->describe().c_str());
    std::printf("frames: %s\n", frames->describe().c_str());
    if (const auto* t = dynamic_cast<const sim::TargetSimController*>(controller.get())) {
      const target::ControllerCounters& c = t->controller().counters();
      std::uint64_t rejected = 0;
      for (const auto n : c.frames_rejected) rejected += n;
      std::printf(
          "supervisor: %s; frames accepted %llu, rejected %llu, dropped %llu; stream timeouts "
          "%llu; drive faults %llu; limited ticks %llu\n",
          target::toString(t->controller().state()),
          static_cast<unsigned long long>(c.frames_accepted),
          static_cast<unsigned long long>(rejected),
          static_cast<unsigned long long>(c.frames_dropped_queue_full),
          static_cast<unsigned long long>(c.stream_timeouts),
          static_cast<unsigned long long>(c.drive_faults),
          static_cast<unsigned long long>(c.limited_ticks));
    }
    std::printf(
        "drives: %s, last return %d; end-stop clamps: %lld; max joint-limit excess: %.3g rad\n",
        setup.backend == sim::DriveBackend::kCia402 ? "Cia402Drives over virtual CAN" : "direct",
        static_cast<int>(r.last_drive_return), static_cast<long long>(r.stop_clamps),
        r.max_joint_limit_excess_rad);
    if (!trace_path.empty())
      std::printf("trace: %s (%lld rows)\n", trace_path.c_str(),
                  static_cast<long long>(r.trace_rows));
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "\ncoverbal-sim: %s\n", e.what());
    return 1;
  }
}
