// Real-time factor of sim-in-loop for the full upper body (14 joints) at the 1 kHz control rate:
// controller -> Cia402Drives -> virtual CAN -> drive emulators -> servos -> Simbody plant, with
// the trace written. References measured in the same run: the plant and servos alone (the rig,
// no bus, no controller) and the plant's fixed-step integration alone.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <sys/utsname.h>

#include "sim/harness/sim_harness.hpp"
#include "sim/controllers/target_sim_controller.hpp"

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
  }
  return m;
}

void runLoop(benchmark::State& state, DriveBackend backend, bool trace) {
  const std::string path =
      (std::filesystem::temp_directory_path() / "coverbal_sim_bench.csv").string();
  double sim_s = 0.0;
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
    const SimRunResult r = h.run(c, *frames, o);
    benchmark::DoNotOptimize(r.ticks);
    sim_s += r.sim_time_s;
  }
  // Real-time factor: simulated seconds per second of this thread's CPU time (kIsRate divides by
  // the measured time, CPU time here), i.e. what one free core achieves on a shared machine.
  state.counters["realtime_factor"] = benchmark::Counter(sim_s, benchmark::Counter::kIsRate);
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
  double sim_s = 0.0;
  for (auto _ : state) {
    for (std::int64_t k = 0; k < periods; ++k) rig.advanceControlPeriod();
    sim_s += kSimSeconds;
  }
  state.counters["realtime_factor"] = benchmark::Counter(sim_s, benchmark::Counter::kIsRate);
}

BENCHMARK(BM_SimInLoop_Cia402_Trace)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SimInLoop_Cia402)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SimInLoop_Direct)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RigOnly)->Unit(benchmark::kMillisecond);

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
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
