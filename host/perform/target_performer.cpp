#include "host/perform/target_performer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>
#include <thread>

#include "host/dds/host_link.hpp"
#include "host/perform/perform_report.hpp"
#include "host/scheduler/runtime_scheduler.hpp"
#include "host/speech/live_playback.hpp"
#include "host/speech/wav_io.hpp"
#include "shared/model/kinematics.hpp"

namespace coverbal::perform {

namespace fs = std::filesystem;

namespace {

const char* supervisorName(std::uint8_t s) {
  switch (s) {
    case coverbal_msgs_SUPERVISOR_STARTING:
      return "STARTING";
    case coverbal_msgs_SUPERVISOR_IDLE:
      return "IDLE";
    case coverbal_msgs_SUPERVISOR_TRACKING:
      return "TRACKING";
    case coverbal_msgs_SUPERVISOR_STOPPING:
      return "STOPPING";
    case coverbal_msgs_SUPERVISOR_FAULT:
      return "FAULT";
    case coverbal_msgs_SUPERVISOR_ESTOP:
      return "ESTOP";
    default:
      return "UNKNOWN";
  }
}

// Set on scope exit: after START a failure still stops the robot; the audio thread always ends.
class RunGuard {
 public:
  RunGuard(host::HostLink& link, std::atomic<bool>& audio_stop, std::thread& audio)
      : link_(link), audio_stop_(audio_stop), audio_(audio) {}
  ~RunGuard() {
    if (armed_) link_.stop();
    audio_stop_ = true;
    if (audio_.joinable()) audio_.join();
  }
  RunGuard(const RunGuard&) = delete;
  RunGuard& operator=(const RunGuard&) = delete;
  void arm() { armed_ = true; }
  void disarm() { armed_ = false; }

 private:
  host::HostLink& link_;
  std::atomic<bool>& audio_stop_;
  std::thread& audio_;
  bool armed_ = false;
};

std::string fmtS(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

}  // namespace

TargetRunResult performOnTarget(const PerformOptions& o, const TargetOptions& t,
                                const ProgressFn& progress, const std::atomic<bool>* abort) {
  TargetRunResult out;
  PerformResult& r = out.result;
  auto aborted = [&] { return abort != nullptr && abort->load(); };
  msgs::DdsSettings settings = msgs::DdsSettings::fromEnvironment();
  if (!t.robot.empty()) settings.partition = t.robot;
  if (t.domain >= 0) settings.domain_id = static_cast<std::uint32_t>(t.domain);
  if (!t.dds_config_uri.empty()) settings.config_uri = t.dds_config_uri;
  PreparedUtterance prepared = prepareUtterance(o, progress);
  const scheduler::PlannedUtterance& p = prepared.plan;
  summariseUtterance(o, prepared, r);
  r.robot = "coverbal-target '" + settings.partition + "' over DDS";
  r.out_dir = o.out_dir;
  makeOutputFolder(p, r);
  auto file = [&](const std::string& role, const std::string& name) {
    return outputFile(r, role, name);
  };
  auto finishAborted = [&](const std::string& why) {
    out.aborted = true;
    out.stop_outcome = why;
    r.warnings.push_back("coverbal perform: aborted: " + why);
    out.warnings = r.warnings;
    return out;
  };
  if (aborted()) return finishAborted("before START; the robot did not move");

  host::HostLink link(settings);
  if (progress) progress({"waiting for coverbal-target '" + settings.partition + "' on DDS", 0, 0});
  // In slices, so that an abort is seen while waiting.
  const std::int64_t wait_until_ns =
      speech::realtimeNowNs() + static_cast<std::int64_t>(t.wait_s * 1e9);
  bool found = false;
  while (!found && !aborted()) {
    const std::int64_t left = wait_until_ns - speech::realtimeNowNs();
    found = link.waitForTarget(std::clamp<std::int64_t>(left, 0, 100'000'000));
    if (left <= 0) break;
  }
  if (!found && aborted()) return finishAborted("before START; the robot did not move");
  if (!found)
    throw PerformError("coverbal perform: no coverbal-target on DDS partition '" +
                       settings.partition + "' (domain " + std::to_string(settings.domain_id) +
                       ") within " + std::to_string(t.wait_s) +
                       " s: start it, or check --robot/--domain");
  if (aborted()) return finishAborted("before START; the robot did not move");
  // Unique per START (CLOCK_REALTIME ns): the target refuses a START of the id it last ran.
  const auto utterance_id = static_cast<std::uint64_t>(speech::realtimeNowNs());
  const std::int64_t epoch_ns = speech::realtimeNowNs() + static_cast<std::int64_t>(t.lead_s * 1e9);
  std::atomic<bool> audio_stop{false};
  speech::PlaybackResult played;  // written by the audio thread, which the guard joins first
  std::thread audio;
  RunGuard guard(link, audio_stop, audio);
  guard.arm();  // START may have reached the target even if its acknowledgement did not
  if (!link.startUtterance(utterance_id, epoch_ns))
    throw PerformError("coverbal perform: the target did not acknowledge START in time");
  out.moved = true;
  r.epoch_s = 0.0;

  // Audio from the same epoch, on its own thread (play() blocks until done or audio_stop).
  if (t.play_audio) {
    speech::PlaybackOptions po;
    po.device = t.audio_device;
    po.stop = &audio_stop;
    audio = std::thread([&played, &p, epoch_ns, po] {  // po by value: it outlives this block
      played = speech::play(p.speech.pcm, p.speech.sample_rate_hz, epoch_ns, po);
    });
  }

  // Run-time production (as in the sim): the robot's joint states step the blackboards and, with
  // --feedback, re-time the preparations; the frames come from it. --batch: the plan's frames.
  std::optional<scheduler::RuntimeScheduler> live;
  if (o.runtime) {
    scheduler::RuntimeConfig rc = runtimeConfig(o, -t.lead_s, t.frame_lead_s);
    rc.control_period_s = 1.0 / prepared.hw.control_rate_hz;
    live.emplace(p, prepared.planner->forwardModel().config(), rc,
                 &prepared.planner->motorPlanner());
    r.runtime = true;
    r.feedback = o.feedback;
  }
  const double frame_lead_s =
      live ? std::max(t.frame_lead_s, 2.0 / o.planner.sampling.rate_hz + 0.005) : t.frame_lead_s;
  r.frame_lead_s = frame_lead_s;

  // Frames ahead of their plan time, never more than max_gap apart; joint states meanwhile.
  const model::RobotModel& robot = *prepared.robot;
  std::vector<double> t_plan;
  std::array<std::vector<Eigen::Vector3d>, 2> p_act;
  std::ofstream js(file("joint_states", "joint_states.csv"), std::ios::binary);
  js << "plan_time_s";
  for (const auto& j : robot.joints()) js << "," << j.name;
  js << "\n";
  std::vector<int> column;  // joint-state index → model joint
  // A BML block's sync points, reported as they are reached.
  std::vector<BmlSyncPoint> bml_points;
  if (!prepared.bml_block.empty())
    bml_points = plannedBmlSyncPoints(prepared.bml_block, prepared.utterance, p, r.command_lead_s);
  std::uint8_t last_state = 255;
  std::optional<coverbal_msgs_ControllerStatus> last_status;
  double last_speed_rad_s = 0.0;  // fastest joint of the newest joint state
  auto planNow = [&] { return 1e-9 * static_cast<double>(speech::realtimeNowNs() - epoch_ns); };
  auto drain = [&] {
    while (auto s = link.takeJointState()) {
      if (column.size() != s->name.size()) {
        column.clear();
        for (const auto& n : s->name) column.push_back(robot.jointIndex(n));
      }
      std::vector<double> q(static_cast<std::size_t>(robot.numJoints()), 0.0);
      std::vector<char> seen(q.size(), 0);
      for (std::size_t i = 0; i < s->name.size() && i < s->position_rad.size(); ++i)
        if (column[i] >= 0) {
          q[static_cast<std::size_t>(column[i])] = s->position_rad[i];
          seen[static_cast<std::size_t>(column[i])] = 1;
        }
      last_speed_rad_s = 0.0;
      for (double v : s->velocity_rad_s) last_speed_rad_s = std::max(last_speed_rad_s, std::abs(v));
      const double tp = 1e-9 * static_cast<double>(s->stamp_realtime_ns - epoch_ns);
      if (!t_plan.empty() && tp <= t_plan.back()) continue;
      t_plan.push_back(tp);
      js << tp;
      for (double v : q) js << "," << v;
      js << "\n";
      std::array<model::ArmJoints, 2> q_arms;
      for (int side = 0; side < 2; ++side) {
        const model::ArmChain& c = robot.arm(static_cast<model::Side>(side));
        model::ArmJoints& qa = q_arms[static_cast<std::size_t>(side)];
        bool complete = true;
        for (int i = 0; i < model::kArmDof; ++i) {
          qa[i] = q[static_cast<std::size_t>(c.joint_index[i])];
          complete = complete && seen[static_cast<std::size_t>(c.joint_index[i])];
        }
        model::ArmData d;
        model::forwardKinematics(c, qa, d);
        p_act[static_cast<std::size_t>(side)].push_back(d.X_WT.translation());
        // A joint state without every joint of the arm: no configuration to re-plan from.
        if (!complete) qa.setConstant(std::numeric_limits<double>::quiet_NaN());
      }
      if (live) live->observe(tp, {p_act[0].back(), p_act[1].back()}, q_arms);
      if (t.bml_feedback && !bml_points.empty())
        for (const BmlSyncPoint* pt : observeBmlSyncPoints(tp, {p_act[0].back(), p_act[1].back()},
                                                           o.onset.radius_m, bml_points))
          t.bml_feedback(toJsonLine(*pt));
    }
    while (auto st = link.takeStatus()) {
      if (st->supervisor_state != last_state) {
        r.supervisor_events.push_back(fmtS("%.3f", planNow()) + " s: " +
                                      (last_state == 255 ? "(start)" : supervisorName(last_state)) +
                                      " -> " + supervisorName(st->supervisor_state));
        last_state = st->supervisor_state;
        if (progress)
          progress({std::string("target ") + supervisorName(last_state), planNow(), p.end_s});
      }
      last_status = *st;
    }
  };
  std::int64_t last_publish = speech::realtimeNowNs();
  std::size_t next_planned = 0;
  frames::TaskFrame f;
  auto nextFrame = [&] {
    if (live) return live->next(f);
    if (next_planned >= p.frames.size()) return false;
    f = p.frames[next_planned++];
    return true;
  };
  while (nextFrame()) {
    if (aborted()) break;
    const std::int64_t due =
        epoch_ns + f.plan_time_ns - static_cast<std::int64_t>(frame_lead_s * 1e9);
    const std::int64_t at =
        std::min(due, last_publish + static_cast<std::int64_t>(t.max_gap_s * 1e9));
    while (speech::realtimeNowNs() < at && !aborted())
      std::this_thread::sleep_for(std::chrono::nanoseconds(
          std::min<std::int64_t>(at - speech::realtimeNowNs(), 2'000'000)));
    if (aborted()) break;
    drain();
    if (live) live->revise(f);  // what the joint states since it was made changed
    frames::TaskFrame g = f;
    g.utterance_id = utterance_id;
    if (!link.publishFrame(g))
      r.warnings.push_back("coverbal perform: a frame could not be published");
    last_publish = std::max(at, speech::realtimeNowNs());
    drain();
  }
  if (!aborted()) link.endUtterance(utterance_id);
  const std::int64_t end_ns = epoch_ns + static_cast<std::int64_t>((p.end_s + t.settle_s) * 1e9);
  while (speech::realtimeNowNs() < end_ns && !aborted()) {
    link.waitForJointState(10'000'000);
    drain();
    if (progress) progress({"simulate", planNow(), p.end_s + t.settle_s});
  }
  guard.disarm();   // the utterance is over (or STOP is sent below): nothing left to stop
  if (aborted()) {  // cut short: the loops above ended early
    // STOP: the supervisor brakes every joint within its acceleration limit, then holds.
    out.aborted = true;
    audio_stop = true;
    const std::int64_t stop_ns = speech::realtimeNowNs();
    const double stop_plan_s = planNow();
    out.stopped_at_s = stop_plan_s;
    const bool sent = link.stop();
    const std::int64_t deadline = stop_ns + static_cast<std::int64_t>(t.stop_wait_s * 1e9);
    while (!out.held && speech::realtimeNowNs() < deadline) {
      link.waitForJointState(10'000'000);
      drain();
      // A status produced after the STOP whose supervisor is neither tracking nor braking.
      out.held = last_status && last_status->stamp_realtime_ns > stop_ns &&
                 last_status->supervisor_state != coverbal_msgs_SUPERVISOR_TRACKING &&
                 last_status->supervisor_state != coverbal_msgs_SUPERVISOR_STOPPING;
    }
    const std::string state = last_status ? supervisorName(last_status->supervisor_state) : "?";
    out.stop_outcome =
        std::string(sent ? "STOP sent" : "STOP could NOT be sent") + " at " +
        fmtS("%.3f", stop_plan_s) + " s plan time; " +
        (out.held ? "the target reported " + state + " (holding) " +
                        fmtS("%.3f",
                             1e-9 * static_cast<double>(last_status->stamp_realtime_ns - stop_ns)) +
                        " s later, fastest joint " + fmtS("%.3f", last_speed_rad_s) + " rad/s"
                  : "the target did not report holding within " + fmtS("%.1f", t.stop_wait_s) +
                        " s (last state " + state + "): check the robot");
    r.warnings.push_back("coverbal perform: aborted: " + out.stop_outcome);
  }
  drain();
  js.close();
  if (audio.joinable()) audio.join();
  out.playback = played.message;
  if (t.play_audio && played.status != speech::PlaybackResult::Status::kPlayed && !out.aborted)
    r.warnings.push_back("coverbal perform: audio: " + played.message);
  if (last_status) {
    const auto& s = *last_status;
    appendNameValues(r.controller_counters, {{"frames_received", s.frames_received},
                                             {"frames_accepted", s.frames_accepted},
                                             {"frames_rejected", s.frames_rejected},
                                             {"commands_rejected", s.commands_rejected},
                                             {"deadline_missed", s.deadline_missed},
                                             {"liveliness_lost", s.liveliness_lost},
                                             {"rt_ticks", s.rt_ticks},
                                             {"rt_overruns", s.rt_overruns},
                                             {"fault_kind", s.fault_kind}});
  }
  r.controller = "target::Controller in coverbal-target (joint states over DDS, " +
                 std::to_string(t_plan.size()) + " samples)";
  if (live) {
    r.frames = live->framesProduced();
    r.runtime_corrections = live->corrections();
    r.runtime_replanned_moves = live->replannedMoves();
    for (int side = 0; side < 2; ++side)
      r.arm_lead_s[static_cast<std::size_t>(side)] = live->armLead(side, 1e300);
    for (const auto& l : live->lateness()) r.lateness_s.push_back(l.late_s);
    for (const auto& a : live->adaptations())
      r.adaptations.push_back("chunk " + std::to_string(a.chunk) + " " + toString(a.kind) + " " +
                              fmtS("%.3f s", a.amount_s) + ": " + a.reason);
    std::ofstream tl(r.files["timeline"], std::ios::binary);
    tl << scheduler::UtterancePlanner::timelineJson(p, live->blackboards(), live->adaptations());
  }
  r.trace_rows = t_plan.size();
  out.joint_states = t_plan.size();
  measureMotion(p, t_plan, p_act, o.onset, r, live ? &*live : nullptr);
  if (!prepared.bml_block.empty()) {
    r.bml_feedback = std::move(bml_points);
    reachBmlSyncPoints(r.gestures, r.bml_feedback);
  }
  file("summary", "summary.json");
  out.json = summaryJson(r);
  out.text = summaryText(r);
  {
    std::ofstream f(r.files["summary"], std::ios::binary);
    f << out.json;
  }
  out.warnings = r.warnings;
  return out;
}

const char* const kTargetOptionsHelp =
    "  --robot NAME           the robot's DDS partition (default $COVERBAL_DDS_PARTITION, else\n"
    "                         coverbal)\n"
    "  --domain N             DDS domain id (default $COVERBAL_DDS_DOMAIN, else 0)\n"
    "  --dds-profile FILE     Cyclone DDS XML (default $CYCLONEDDS_URI, else the shipped\n"
    "                         loopback profile)\n"
    "  --no-audio             do not play the speech live (it is written to speech.wav)\n"
    "  --audio-device NAME    ALSA playback device for the live speech (default default)\n"
    "  --lead S               plan time 0 this long after START (default 1.0)\n"
    "  --wait S               how long to wait for the target on DDS (default 10)\n";

double parseNumberArg(const std::string& opt, const std::string& v) {
  char* end = nullptr;
  const double d = std::strtod(v.c_str(), &end);
  if (v.empty() || *end != '\0' || !std::isfinite(d))
    throw std::invalid_argument(opt + " expects a number, got '" + v + "'");
  return d;
}

bool parseTargetOption(const std::vector<std::string>& args, std::size_t& i, TargetOptions& t) {
  const std::string& a = args[i];
  auto next = [&]() -> const std::string& {
    if (i + 1 >= args.size()) throw std::invalid_argument("option " + a + " needs a value");
    return args[++i];
  };
  if (a == "--robot") {
    t.robot = next();
  } else if (a == "--domain") {
    const double d = parseNumberArg(a, next());
    if (d < 0 || d > 232 || d != static_cast<int>(d))
      throw std::invalid_argument("--domain takes 0..232");
    t.domain = static_cast<int>(d);
  } else if (a == "--lead") {
    t.lead_s = parseNumberArg(a, next());
    if (t.lead_s < 0.05) throw std::invalid_argument("--lead must be >= 0.05 s");
  } else if (a == "--no-audio") {
    t.play_audio = false;
  } else if (a == "--audio-device") {
    t.audio_device = next();
  } else if (a == "--dds-profile") {
    t.dds_config_uri = "file://" + next();
  } else if (a == "--wait") {
    t.wait_s = parseNumberArg(a, next());
    if (t.wait_s < 0.0) throw std::invalid_argument("--wait must be >= 0");
  } else {
    return false;
  }
  return true;
}

}  // namespace coverbal::perform
