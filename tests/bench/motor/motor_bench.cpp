// Planning + sampling of a 3-chunk utterance on the reference robot (TTS excluded): the
// "planning + sampling" figure of docs/PERFORMANCE.md (goal ≤ 2 ms, issues #8 and #12).
//
// The figure (BM_Kitchen3Chunk/N): the kitchen study's 3-chunk instructions
// (examples/kitchen/instructionN.murml, N = 2, 4, 6) through the scheduler's whole plan() —
// gesture forms, forward-model preparation estimates, chunk timing and pause insertion, the motor
// plan with IK feasibility, adaptive frame sampling (strategy 3, 20 frames/s, 2 mm / 2°) and the
// blackboards. The MURML is parsed and bound, and the speech synthesised (espeak-ng), once before
// timing: TTS is excluded; each iteration gets its own copy of the synthesised speech, made outside
// the timed region (the planner inserts pauses into it), and frees the previous result there.
// The synthetic utterance below (BM_Plan, BM_Sample, BM_PlanAndSample) splits the motor layer's
// share into planning and the three sampling strategies. Reference in the same run: tabulating the
// finished plan at the target's 1 kHz (what streaming every tick would cost).
#include <benchmark/benchmark.h>

#include <fstream>
#include <map>
#include <memory>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>

#include "host/conditions/scenario.hpp"
#include "host/motor/frame_sampler.hpp"
#include "host/motor/motor_planner.hpp"
#include "host/murml/parser.hpp"
#include "host/murml/values.hpp"
#include "host/scheduler/runtime_scheduler.hpp"
#include "host/scheduler/utterance_planner.hpp"
#include "host/speech/espeak_synthesizer.hpp"
#include "shared/config/hardware_config.hpp"

namespace {

using namespace coverbal;
using namespace coverbal::motor;

struct Setup {
  config::HardwareConfig hw = config::loadHardwareConfig(config::referenceHardwarePath());
  model::RobotModel model = config::loadRobot(config::referenceUrdfPath(), hw);
  // The default planner checks feasibility by IK (IkFeasibility); the second one with the
  // workspace checker alone, for comparison.
  MotorPlanner planner{model, config::restPose(model, hw), hw.hand_presets,
                       VirtualHuman::load(VirtualHuman::referencePath())};
  MotorPlanner planner_workspace{model, config::restPose(model, hw), hw.hand_presets,
                                 VirtualHuman::load(VirtualHuman::referencePath()),
                                 std::make_shared<WorkspaceFeasibility>(model)};
  MotorRequest request;

  Setup() {
    // Chunk 1 (stroke at 0.6 s): "The bathroom is over there" — flat right hand, palm right,
    // fingers away, moved outwards at shoulder height; gaze follows.
    GestureSpec g1;
    g1.id = "chunk1-deictic";
    g1.timing.stroke_start_s = 0.6;
    g1.timing.hold_s = 0.3;
    ArmMovement a1;
    a1.side = model::Side::kRight;
    a1.p_WH_start = {0.30, -0.15, 0.38};
    a1.orientation = {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, -1, 0)};
    MovementSegment s1;
    s1.kind = MovementSegment::Kind::kLinear;
    s1.p_W_end = Eigen::Vector3d(0.38, -0.32, 0.40);
    a1.segments = {s1};
    g1.arms = {a1};
    g1.gaze = GazeTarget{Eigen::Vector3d(1.0, -0.8, 0.5)};
    // Chunk 2 (stroke at 2.4 s): a symmetrical two-handed curve ("round like this"), SymMS.
    GestureSpec g2;
    g2.id = "chunk2-iconic";
    g2.timing.stroke_start_s = 2.4;
    g2.timing.hold_s = 0.2;
    ArmMovement a2;
    a2.side = model::Side::kRight;
    a2.p_WH_start = {0.32, -0.08, 0.42};
    a2.orientation = {Eigen::Vector3d(1, 0, 0.3), Eigen::Vector3d(0, 1, 0)};
    MovementSegment c;
    c.kind = MovementSegment::Kind::kCurve;
    c.p_W_end = Eigen::Vector3d(0.32, -0.10, 0.22);
    c.normal_W = {1, 0, 0};
    c.shape = CurveShape::kLeftC;
    c.extent = 0.8;
    MovementSegment c2 = c;
    c2.p_W_end = Eigen::Vector3d(0.36, -0.12, 0.30);
    c2.shape = CurveShape::kLeftS;
    c2.extent = 0.5;
    a2.segments = {c, c2};
    g2.arms = {a2};
    g2.symmetry = Symmetry{};
    // Chunk 3 (stroke at 4.6 s): pointing, then a chop of the hand.
    GestureSpec g3;
    g3.id = "chunk3-beat";
    g3.timing.stroke_start_s = 4.6;
    g3.timing.hold_s = 0.4;
    ArmMovement a3;
    a3.side = model::Side::kRight;
    a3.hand_shape = frames::HandShape::kPointing;
    a3.p_WH_start = {0.33, -0.20, 0.36};
    a3.orientation = {Eigen::Vector3d(1, 0, 0.2), Eigen::Vector3d(0, 0, -1)};
    MovementSegment ch;
    ch.kind = MovementSegment::Kind::kChop;
    ch.chop_start_dir_W = {1, 0, 0.4};
    ch.chop_end_dir_W = {1, 0, -0.3};
    ch.hand_shape = frames::HandShape::kOpen;
    MovementSegment back;
    back.kind = MovementSegment::Kind::kVia;
    back.via_W = {{0.36, -0.26, 0.33}};
    back.p_W_end = Eigen::Vector3d(0.32, -0.30, 0.40);
    a3.segments = {ch, back};
    g3.arms = {a3};
    g3.gaze = GazeTarget{Eigen::Vector3d(1.2, -0.4, 0.3)};
    request.gestures = {g1, g2, g3};
  }
};

const Setup& setup() {
  static const Setup s;
  return s;
}

void BM_Plan(benchmark::State& state) {
  const Setup& s = setup();
  for (auto _ : state) {
    MotorPlan plan = s.planner.plan(s.request);
    benchmark::DoNotOptimize(plan);
  }
}
BENCHMARK(BM_Plan)->Unit(benchmark::kMicrosecond);

void BM_Plan_WorkspaceChecker(benchmark::State& state) {
  const Setup& s = setup();
  for (auto _ : state) {
    MotorPlan plan = s.planner_workspace.plan(s.request);
    benchmark::DoNotOptimize(plan);
  }
}
BENCHMARK(BM_Plan_WorkspaceChecker)->Unit(benchmark::kMicrosecond);

void BM_Sample(benchmark::State& state) {
  const Setup& s = setup();
  const MotorPlan plan = s.planner.plan(s.request);
  SamplingOptions o;
  o.strategy = static_cast<SamplingStrategy>(state.range(0));
  o.every_n = 1;
  SamplingReport r;
  for (auto _ : state) {
    auto frames = FrameSampler::sample(plan, o, r);
    benchmark::DoNotOptimize(frames);
  }
  state.counters["frames"] = static_cast<double>(r.samples);
  state.counters["worst_mm"] = r.worst.position_m * 1e3;
  state.counters["worst_deg"] = r.worst.orientation_rad * 180.0 / std::numbers::pi;
  state.counters["gaze_deg"] = r.worst.gaze_rad * 180.0 / std::numbers::pi;
  state.counters["span_s"] = plan.endTime() - plan.startTime();
}
BENCHMARK(BM_Sample)->Arg(1)->Arg(2)->Arg(3)->Unit(benchmark::kMicrosecond);

// The figure: plan + adaptive sampling (strategy 3, 20 frames/s grid, 2 mm / 2°).
void BM_PlanAndSample(benchmark::State& state) {
  const Setup& s = setup();
  SamplingOptions o;
  SamplingReport r;
  for (auto _ : state) {
    MotorPlan plan = s.planner.plan(s.request);
    auto frames = FrameSampler::sample(plan, o, r);
    benchmark::DoNotOptimize(frames);
  }
  state.counters["frames"] = static_cast<double>(r.samples);
  state.counters["worst_mm"] = r.worst.position_m * 1e3;
  state.counters["gaze_deg"] = r.worst.gaze_rad * 180.0 / std::numbers::pi;
  state.counters["within_tol"] = r.within_tolerance ? 1.0 : 0.0;
}
BENCHMARK(BM_PlanAndSample)->Unit(benchmark::kMicrosecond);

// ---- The kitchen study's 3-chunk instructions through the scheduler ----

struct Kitchen {
  config::HardwareConfig hw = config::loadHardwareConfig(config::referenceHardwarePath());
  model::RobotModel robot = config::loadRobot(config::referenceUrdfPath(), hw);
  scheduler::UtterancePlanner planner{robot, hw};
  struct Instruction {
    murml::Utterance utterance;
    speech::Utterance speech;  // synthesised once (TTS excluded from the timing)
    int chunks = 0;            // as the scenario declares
  };
  std::map<int, Instruction> instructions;

  Kitchen() {
    const std::string dir = std::string(COVERBAL_SOURCE_DIR) + "/examples/kitchen/";
    const conditions::Scenario scenario = conditions::loadScenario(dir + "kitchen.scenario.json");
    std::map<std::string, std::string> bindings;  // the study's places, as `coverbal perform`
    for (const auto& place : scenario.places)
      bindings[place.name] =
          murml::format(murml::ValueData(planner.taskSpace().locationOfPoint_W(place.p_W_m)));
    for (const auto& u : scenario.utterances) {
      if (u.role != "instruction" || u.chunks != 3) continue;
      murml::ParseResult parsed = murml::parseFile(u.file);
      if (!parsed.ok()) throw std::runtime_error(u.file + ": does not parse");
      murml::Document doc = std::move(*parsed.document);
      for (const auto& d : murml::bind(doc, bindings))
        if (d.severity == murml::Severity::kError) throw std::runtime_error(d.str());
      Instruction in;
      in.utterance = doc.utterances.at(0);
      in.speech = speech::synthesize(scheduler::UtterancePlanner::speechInput(in.utterance));
      in.chunks = u.chunks;
      instructions[std::stoi(u.id.substr(std::string("instruction").size()))] = std::move(in);
    }
  }
};

const Kitchen& kitchen() {
  static const Kitchen k;
  return k;
}

// The kitchen instruction the benchmark's argument names; null (the run skipped with why) when
// it is not one of the 3-chunk instructions.
const Kitchen::Instruction* instructionOf(benchmark::State& state) {
  const Kitchen& k = kitchen();
  const auto it = k.instructions.find(static_cast<int>(state.range(0)));
  if (it != k.instructions.end()) return &it->second;
  state.SkipWithError("not a 3-chunk instruction of examples/kitchen");
  return nullptr;
}

// The figure: one 3-chunk kitchen instruction, planned and sampled (TTS excluded).
void BM_Kitchen3Chunk(benchmark::State& state) {
  const Kitchen& k = kitchen();
  const Kitchen::Instruction* found = instructionOf(state);
  if (!found) return;
  const Kitchen::Instruction& in = *found;
  scheduler::PlannedUtterance p;
  for (auto _ : state) {
    state.PauseTiming();
    speech::Utterance speech = in.speech;
    p = scheduler::PlannedUtterance{};  // the previous result is freed outside the timing too
    state.ResumeTiming();
    p = k.planner.plan(in.utterance, std::move(speech));
    benchmark::DoNotOptimize(p);
  }
  state.counters["chunks"] = static_cast<double>(p.chunks.size());
  state.counters["gestures"] = static_cast<double>(p.gestures.size());
  state.counters["frames"] = static_cast<double>(p.sampling.samples);
  state.counters["span_s"] = p.motion.endTime() - p.motion.startTime();
  state.counters["within_tol"] = p.sampling.within_tolerance ? 1.0 : 0.0;
  state.counters["infeasible"] = static_cast<double>(p.motion.report().infeasible.size());
}
BENCHMARK(BM_Kitchen3Chunk)->Arg(2)->Arg(4)->Arg(6)->Unit(benchmark::kMicrosecond);

// Run-time production of the same instructions (scheduler::RuntimeScheduler, what perform runs
// in lock-step with the plant): every control tick's observe() at 1 kHz with the wrists a robot
// on its model would show (the plan, lagged by the calibrated servo lag) and arm joints off the
// planner's branch (rest with the right shoulder yaw 0.3 rad out), so that every joint move
// from a standstill is re-planned from them (IK settle included where the arm still moves),
// every frame of the rate-r stream and the feedback checks, correcting (--feedback). The batch
// plan is made once, outside the timing. Per iteration: the whole utterance; the counter
// per_chunk_us is one chunk's share, the figure of issue 20 (re-planning a chunk from a measured
// state, ≤ 2 ms).
void BM_RuntimeKitchen3Chunk(benchmark::State& state) {
  const Kitchen& k = kitchen();
  const Kitchen::Instruction* in = instructionOf(state);
  if (!in) return;
  const scheduler::PlannedUtterance p = k.planner.plan(in->utterance, in->speech);
  const scheduler::ForwardModelConfig& fm = k.planner.config().forward;
  // The wrists of a robot on its model: the plan at t − servo lag, tabulated outside the timing.
  const double t0 = -0.5, t1 = p.end_s + 0.5;
  std::vector<std::array<Eigen::Vector3d, 2>> wrists;
  PlanSample ps;
  for (double t = t0; t < t1; t += 1e-3) {
    const double tc = std::clamp(t - fm.servo_lag_s, p.motion.startTime(), p.motion.endTime());
    p.motion.evaluate(tc, ps, false);
    wrists.push_back({ps.arm[0].p_WH, ps.arm[1].p_WH});
  }
  std::array<model::ArmJoints, 2> q = {k.planner.motorPlanner().restJoints(model::Side::kLeft),
                                       k.planner.motorPlanner().restJoints(model::Side::kRight)};
  q[1][2] += 0.3;
  std::size_t frames = 0;
  int corrections = 0, replanned = 0;
  for (auto _ : state) {
    scheduler::RuntimeConfig rc;
    rc.start_s = t0;
    rc.replan_preparations = true;  // the cost of re-planning every move it can
    scheduler::RuntimeScheduler rs(p, fm, rc, &k.planner.motorPlanner());
    frames::TaskFrame held;
    bool have = rs.next(held);
    for (std::size_t i = 0; i < wrists.size(); ++i) {
      const double t = t0 + 1e-3 * static_cast<double>(i);
      if (have) rs.revise(held);
      while (have && 1e-9 * static_cast<double>(held.plan_time_ns) - rc.frame_lead_s <= t)
        have = rs.next(held);
      rs.observe(t, wrists[i], q);
    }
    frames = rs.framesProduced();
    corrections = rs.corrections();
    replanned = rs.replannedMoves();
    benchmark::DoNotOptimize(held);
  }
  state.counters["chunks"] = static_cast<double>(p.chunks.size());
  state.counters["frames"] = static_cast<double>(frames);
  state.counters["corrections"] = corrections;
  state.counters["replanned"] = replanned;
  // kInvert of a rate: seconds per (iteration × value); value = chunks × 1e-6 gives µs per chunk.
  state.counters["per_chunk_us"] = benchmark::Counter(
      1e-6 * static_cast<double>(p.chunks.size()),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_RuntimeKitchen3Chunk)->Arg(2)->Arg(4)->Arg(6)->Unit(benchmark::kMicrosecond);

// Reference: evaluate the finished plan at 1 kHz over its span.
void BM_Reference_Tabulate1kHz(benchmark::State& state) {
  const Setup& s = setup();
  const MotorPlan plan = s.planner.plan(s.request);
  PlanSample sample;
  for (auto _ : state) {
    for (double t = plan.startTime(); t <= plan.endTime(); t += 1e-3) {
      plan.evaluate(t, sample);
      benchmark::DoNotOptimize(sample);
    }
  }
}
BENCHMARK(BM_Reference_Tabulate1kHz)->Unit(benchmark::kMicrosecond);

void machineContext() {
  std::ifstream cpu("/proc/cpuinfo");
  std::string line;
  while (std::getline(cpu, line)) {
    if (line.rfind("model name", 0) == 0) {
      benchmark::AddCustomContext("cpu_model", line.substr(line.find(':') + 2));
      break;
    }
  }
  std::ifstream ver("/proc/sys/kernel/osrelease");
  if (std::getline(ver, line)) benchmark::AddCustomContext("kernel", line);
}

}  // namespace

int main(int argc, char** argv) {
  machineContext();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
