// Request -> first frame at the target, over DDS (issue #12): the time from the moment the host
// is asked to perform an utterance until the target's RT loop accepts the utterance's first
// frame. Two processes on one machine over the shipped loopback profile: this process is the
// host, a spawned `coverbal-target --sim` (or --virtual-can) is the target.
//
// One repetition, what `coverbal perform --target` does up to its first frame:
//   t_request     the host is asked to perform (examples/kitchen/instruction2.murml, 3 chunks)
//   prepare       perform::prepareUtterance: parse and bind the MURML, espeak-ng synthesis (its
//                 "speech" stage, timed separately through the progress callback), plan and
//                 sample the frames. A running host keeps its robot model and planner between
//                 requests (BM_RequestToFirstFrame/0/0/500, the figure of record); /x/1 builds them
//                 per request as each `coverbal perform --target` process does (URDF, hardware
//                 file, the planner's workspace and IK feasibility tables: tens of ms)
//   START         HostLink::startUtterance, epoch = now + the product's lead (1 s), waits until
//                 the target's reader has acknowledged it (reliable control topic)
//   first frame   HostLink::publishFrame of the plan's first frame, straight after the ack
//   t_accepted    the target's RT loop takes it from its handoff and stores it
//                 (ControllerStatus.first_frame_monotonic_ns, stamped on the RT thread with
//                 CLOCK_MONOTONIC, read back here from rt/coverbal/status)
// total = t_accepted - t_request, both CLOCK_MONOTONIC: valid only with host and target on one
// machine (across machines use first_frame_realtime_ns with PTP/chrony-synchronised clocks).
// Not included: process start and DDS discovery (the host's participant is up and matched, as
// in a running host; the one-off connect time is reported as connect_ms), and the lead a
// product run deliberately waits before its first frame (`coverbal perform --target` publishes
// frames frame_lead_s = 0.3 s ahead of their plan time, i.e. ~0.7 s after START with the
// default 1 s lead: a scheduling margin, not latency). The first repetition is a warm-up (it
// starts the speech zygote and fills the file caches) and is reported as cold_total_ms.
//
//   first_frame_bench [--first_frame_reps=N] [--murml=FILE] [google benchmark flags]
// Run from the repository root (example paths are relative to it).
#include <benchmark/benchmark.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "host/dds/host_link.hpp"
#include "host/perform/perform_engine.hpp"
#include "host/perform/target_performer.hpp"
#include "tests/bench/percentile.hpp"
#include "tests/support/process.hpp"

namespace {

using namespace coverbal;

int g_reps = 50;
std::string g_murml = "examples/kitchen/instruction2.murml";

std::int64_t monoNs() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return std::int64_t{ts.tv_sec} * 1'000'000'000 + ts.tv_nsec;
}
std::int64_t realtimeNs() {
  timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  return std::int64_t{ts.tv_sec} * 1'000'000'000 + ts.tv_nsec;
}

using bench::percentile;

// One repetition's intervals, ms.
struct Sample {
  double total = 0, parse_load = 0, tts = 0, plan = 0, start_ack = 0, frame = 0;
  double noTts() const { return total - tts; }
  double dds() const { return start_ack + frame; }  // prepared -> accepted
};

class Session {
 public:
  Session(const msgs::DdsSettings& settings, std::uint64_t first_id)
      : link_(settings), next_id_(first_id) {}
  host::HostLink& link() { return link_; }

  // One request; nullopt (with *why) when the target did not take it.
  // warm: the robot model and planner of the previous request are kept (a running host, e.g.
  // the study console); cold: built again, as each `coverbal perform --target` run does.
  std::optional<Sample> request(const perform::PerformOptions& o, bool warm, std::string* why) {
    Sample s;
    std::int64_t t_speech = 0, t_plan = 0;
    const perform::ProgressFn progress = [&](const perform::PerformProgress& p) {
      if (p.stage == "speech") t_speech = monoNs();
      if (p.stage == "plan") t_plan = monoNs();
    };
    const std::int64_t t_request = monoNs();
    last_ = perform::prepareUtterance(o, warm ? std::move(last_) : perform::PreparedUtterance{},
                                      progress);
    const perform::PreparedUtterance& prepared = last_;
    const std::int64_t t_prepared = monoNs();
    if (prepared.plan.frames.empty()) {
      *why = o.murml_path + ": the plan has no frames";
      return std::nullopt;
    }
    const std::uint64_t id = next_id_++;
    const std::int64_t lead_ns = static_cast<std::int64_t>(perform::TargetOptions{}.lead_s * 1e9);
    if (!link_.startUtterance(id, realtimeNs() + lead_ns, 5'000'000'000)) {
      *why = "START not acknowledged";
      return std::nullopt;
    }
    const std::int64_t t_started = monoNs();
    frames::TaskFrame f = prepared.plan.frames.front();
    f.utterance_id = id;
    if (!link_.publishFrame(f)) {
      *why = "publishFrame failed";
      return std::nullopt;
    }
    // The status comes at the bridge's state rate (100 Hz) with the joint states: block on
    // those (no polling: on 2 cores a polling host steals the target's CPU).
    std::int64_t accepted = 0;
    for (const std::int64_t give_up = monoNs() + 5'000'000'000;
         accepted == 0 && monoNs() < give_up;) {
      link_.waitForJointState(100'000'000);
      link_.takeJointState();
      while (auto st = link_.takeStatus()) {
        last_status_ = *st;
        if (st->first_frame_utterance_id == id && st->first_frame_monotonic_ns != 0)
          accepted = st->first_frame_monotonic_ns;
      }
    }
    link_.cancelUtterance(id);
    if (accepted == 0) {
      const coverbal_msgs_ControllerStatus& st = last_status_;
      *why = "no status with the first frame of utterance " + std::to_string(id) +
             " within 5 s (target: utterance " + std::to_string(st.first_frame_utterance_id) +
             ", supervisor state " + std::to_string(st.supervisor_state) + ", " +
             std::to_string(st.frames_accepted) + " frames accepted by its bridge, " +
             std::to_string(st.frames_rejected) + " rejected, " +
             std::to_string(st.deadline_missed) + " frame deadlines missed)";
      return std::nullopt;
    }
    const auto ms = [](std::int64_t a, std::int64_t b) {
      return 1e-6 * static_cast<double>(b - a);
    };
    s.total = ms(t_request, accepted);
    s.parse_load = ms(t_request, t_speech);
    s.tts = ms(t_speech, t_plan);
    s.plan = ms(t_plan, t_prepared);
    s.start_ack = ms(t_prepared, t_started);
    s.frame = ms(t_started, accepted);
    return s;
  }

 private:
  host::HostLink link_;
  std::uint64_t next_id_;
  perform::PreparedUtterance last_;
  coverbal_msgs_ControllerStatus last_status_{};
};

// First argument 0: coverbal-target --sim (the RT loop on the Simbody plant, paced to the wall
// clock by the sim harness); 1: --virtual-can (target::RtThread at 1 kHz, SCHED_FIFO where
// permitted, emulated CiA 402 drives: the robot PC's loop without hardware). Second argument 0:
// a running host (robot model and planner configured once, kept between requests); 1: every
// request configures them again, as a `coverbal perform --target` process does. Third argument:
// ms between a request's CANCEL (sent once its first frame was seen) and the next request; 500:
// the previous command long acknowledged, as when utterances follow each other; 50: back to back
// (the START is then written within ~100 ms of the previous command, and its acknowledgement
// was seen to wait up to ~200 ms).
void BM_RequestToFirstFrame(benchmark::State& state) {
  const bool sim = state.range(0) == 0;
  const bool warm = state.range(1) == 0;
  const int gap_ms = static_cast<int>(state.range(2));
  msgs::DdsSettings s;
  s.domain_id =
      1 + static_cast<std::uint32_t>(
              (getpid() + 3 + state.range(0) * 4 + state.range(1) * 2 + (gap_ms < 500)) % 200);
  s.partition = "bench-first-frame";
  s.config_uri = msgs::profileUri("loopback");
  const std::map<std::string, std::string> env = {
      {"COVERBAL_DDS_DOMAIN", std::to_string(s.domain_id)},
      {"COVERBAL_DDS_PARTITION", s.partition},
      {"CYCLONEDDS_URI", s.config_uri}};
  testing::ChildProcess target({COVERBAL_TARGET_BIN, sim ? "--sim" : "--virtual-can", "--quiet"},
                               env);
  if (!target.started() ||
      !target.waitForOutput("drives enabled, running", std::chrono::seconds(120))) {
    state.SkipWithError(("coverbal-target did not start: " + target.out()).c_str());
    return;
  }
  const std::int64_t t_connect = monoNs();
  Session session(s, sim ? 1000 : 2000);
  if (!session.link().waitForTarget(60'000'000'000)) {
    state.SkipWithError("coverbal-target not matched on DDS");
    return;
  }
  const double connect_ms = 1e-6 * static_cast<double>(monoNs() - t_connect);
  perform::PerformOptions o;
  o.murml_path = g_murml;
  std::string why;
  const std::optional<Sample> cold = session.request(o, warm, &why);  // warm-up
  if (!cold) {
    state.SkipWithError(("warm-up: " + why).c_str());
    return;
  }
  std::vector<Sample> samples;
  int lost = 0;
  for (auto _ : state) {
    std::this_thread::sleep_for(std::chrono::milliseconds(gap_ms));
    const std::optional<Sample> x = session.request(o, warm, &why);
    if (!x) {
      ++lost;
      state.SetIterationTime(5.0);
      continue;
    }
    state.SetIterationTime(x->total * 1e-3);
    samples.push_back(*x);
  }
  std::map<std::string, std::vector<double>> series;
  for (const Sample& x : samples) {
    series["total"].push_back(x.total);
    series["no_tts"].push_back(x.noTts());
    series["parse_load"].push_back(x.parse_load);
    series["tts"].push_back(x.tts);
    series["plan"].push_back(x.plan);
    series["start_ack"].push_back(x.start_ack);
    series["frame"].push_back(x.frame);
    series["dds"].push_back(x.dds());
  }
  for (const auto& [name, v] : series) {
    state.counters[name + "_median_ms"] = percentile(v, 0.5);
    state.counters[name + "_p99_ms"] = percentile(v, 0.99);
    state.counters[name + "_max_ms"] = percentile(v, 1.0);
  }
  state.counters["cold_total_ms"] = cold->total;
  state.counters["connect_ms"] = connect_ms;
  state.counters["reps"] = static_cast<double>(samples.size());
  state.counters["lost"] = lost;
  state.SetLabel(std::string(sim ? "coverbal-target --sim" : "coverbal-target --virtual-can") +
                 (warm ? ", running host" : ", configured per request") + ", " +
                 std::to_string(gap_ms) + " ms after the previous request, " + g_murml);
  if (lost > 0) state.SkipWithError(("a request was lost: " + why).c_str());
  target.signal(SIGTERM);
  target.wait(std::chrono::seconds(60));
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i) {
    if (std::strncmp(argv[i], "--first_frame_reps=", 19) == 0)
      g_reps = std::max(1, std::atoi(argv[i] + 19));
    else if (std::strncmp(argv[i], "--murml=", 8) == 0)
      g_murml = argv[i] + 8;
    else
      args.push_back(argv[i]);
  }
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  benchmark::RegisterBenchmark("BM_RequestToFirstFrame", BM_RequestToFirstFrame)
      ->Args({0, 0, 500})
      ->Args({0, 0, 50})
      ->Args({0, 1, 500})
      ->Args({1, 0, 500})
      ->Iterations(g_reps)
      ->UseManualTime()
      ->Unit(benchmark::kMillisecond);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
