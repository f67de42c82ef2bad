// Real-time factor of sim-in-loop for the full upper body (14 joints) at the 1 kHz control rate
// of the hardware file: the target's real controller (target::Controller through
// TargetSimController) -> Cia402Drives -> three virtual CAN buses -> 14 HAL drive emulators ->
// servos (2 kHz) -> Simbody plant, circling both wrists, with the CSV trace written.
//
// Counters (per run of kSimSeconds of simulated time):
//   rtf_wall  simulated seconds per second of wall-clock time: the reference is real time
//             (1.0 = as fast as the robot would move; what `coverbal-sim` prints).
//   rtf_cpu   simulated seconds per second of this thread's CPU time: what one free core
//             achieves (on this shared machine the wall figure is inflated by the other load).
// References measured in the same run: the same loop without the trace, with the direct
// JointDrives bridge instead of CAN, and the rig alone (servos + plant, no controller, no bus),
// so the cost of each layer shows as a ratio.
#include <benchmark/benchmark.h>
#include <sys/utsname.h>
#include <time.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "sim/controllers/target_sim_controller.hpp"
#include "sim/harness/sim_harness.hpp"

namespace coverbal::sim {
namespace {

constexpr double kSimSeconds = 2.0;

SimSetup setup(DriveBackend backend) {
  SimSetup s;
  s.urdf_path = config::referenceUrdfPath();
  s.hardware_path = config::referenceHardwarePath();
  s.config = loadSimConfig(defaultSimConfigPath());
  s.backend = backend;
  return s;
}

ReferenceMotion circle(const SimHarness& h) {
  ReferenceMotion m;
  m.kind = ReferenceMotion::Kind::kCircle;
  for (int s = 0; s < 2; ++s) {
    const model::ArmChain& c = h.model().arm(static_cast<model::Side>(s));
    model::ArmJoints q;
    for (int i = 0; i < model::kArmDof; ++i)
      q[i] = h.initialPose()[static_cast<std::size_t>(c.joint_index[i])];
    model::ArmData d;
    model::forwardKinematics(c, q, d);
    (s == 0 ? m.p_W_rest_left : m.p_W_rest_right) = d.X_WT.translation();
    (s == 0 ? m.R_W_rest_left : m.R_W_rest_right) = Eigen::Quaterniond(d.X_WT.linear());
  }
  return m;
}

double threadCpu_s() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

double wall_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void report(benchmark::State& state, double sim_s, double wall, double cpu) {
  state.counters["rtf_wall"] = sim_s / wall;
  state.counters["rtf_cpu"] = sim_s / cpu;
}

void runLoop(benchmark::State& state, DriveBackend backend, bool trace) {
  const std::string path =
      (std::filesystem::temp_directory_path() / "coverbal_sim_bench.csv").string();
  double sim_s = 0.0, wall = 0.0, cpu = 0.0;
  for (auto _ : state) {
    state.PauseTiming();
    SimHarness h(setup(backend));
    SimRunOptions o;
    o.duration_s = kSimSeconds;
    if (trace) o.trace_path = path;
    TargetSimController c(h.model(), h.hardware(), h.drives(), o.epoch_s);
    const ReferenceMotion m = circle(h);
    auto frames = makeReferenceSource(m, 50.0, kSimSeconds);
    state.ResumeTiming();
    const double w0 = wall_s(), c0 = threadCpu_s();
    const SimRunResult r = h.run(c, *frames, o);
    wall += wall_s() - w0;
    cpu += threadCpu_s() - c0;
    benchmark::DoNotOptimize(r.ticks);
    sim_s += r.sim_time_s;
    if (r.last_drive_return != hal::DriveReturn::kOk ||
        c.controller().state() != target::SupervisorState::kTracking)
      state.SkipWithError("the controller did not track (drives or supervisor not ok)");
  }
  report(state, sim_s, wall, cpu);
  std::filesystem::remove(path);
}

void BM_SimInLoop_Cia402_Trace(benchmark::State& state) {
  runLoop(state, DriveBackend::kCia402, true);
}
void BM_SimInLoop_Cia402(benchmark::State& state) {
  runLoop(state, DriveBackend::kCia402, false);
}
void BM_SimInLoop_Direct(benchmark::State& state) {
  runLoop(state, DriveBackend::kDirect, false);
}

// Reference: the rig alone (servos + plant), holding the rest pose.
void BM_RigOnly(benchmark::State& state) {
  const auto hw = config::loadHardwareConfig(config::referenceHardwarePath());
  const auto model = config::loadRobot(config::referenceUrdfPath(), hw);
  SimRig rig(model, config::referenceUrdfPath(), hw, loadSimConfig(defaultSimConfigPath()));
  rig.reset(config::restPose(model, hw));
  const auto periods = static_cast<std::int64_t>(kSimSeconds * hw.control_rate_hz);
  double sim_s = 0.0, wall = 0.0, cpu = 0.0;
  for (auto _ : state) {
    const double w0 = wall_s(), c0 = threadCpu_s();
    for (std::int64_t k = 0; k < periods; ++k) rig.advanceControlPeriod();
    wall += wall_s() - w0;
    cpu += threadCpu_s() - c0;
    sim_s += kSimSeconds;
  }
  report(state, sim_s, wall, cpu);
}

BENCHMARK(BM_SimInLoop_Cia402_Trace)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SimInLoop_Cia402)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SimInLoop_Direct)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RigOnly)->Unit(benchmark::kMillisecond);

std::string loadAverage() {
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  in >> a >> b >> c;
  return a + " " + b + " " + c;
}

}  // namespace
}  // namespace coverbal::sim

int main(int argc, char** argv) {
  struct utsname u {};
  uname(&u);
  std::string cpu = "unknown";
  std::ifstream info("/proc/cpuinfo");
  for (std::string line; std::getline(info, line);)
    if (line.rfind("model name", 0) == 0) {
      cpu = line.substr(line.find(':') + 2);
      break;
    }
  benchmark::AddCustomContext("cpu_model", cpu);
  benchmark::AddCustomContext("kernel", std::string(u.sysname) + " " + u.release);
  benchmark::AddCustomContext("loadavg_at_start", coverbal::sim::loadAverage());
  benchmark::AddCustomContext("rtf_reference", "real time (rtf_wall: sim s / wall s)");
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  std::fprintf(stderr, "load average at end: %s\n", coverbal::sim::loadAverage().c_str());
  return 0;
}
