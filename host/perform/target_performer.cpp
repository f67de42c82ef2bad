#include "host/perform/target_performer.hpp"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <thread>

#include "host/dds/host_link.hpp"
#include "host/perform/perform_report.hpp"
#include "host/speech/live_playback.hpp"
#include "host/speech/wav_io.hpp"
#include "shared/model/kinematics.hpp"

namespace coverbal::perform {

namespace fs = std::filesystem;

namespace {

void sleepUntilRealtime(std::int64_t t_ns) {
  while (true) {
    const std::int64_t now = speech::realtimeNowNs();
    if (now >= t_ns) return;
    std::this_thread::sleep_for(
        std::chrono::nanoseconds(std::min<std::int64_t>(t_ns - now, 2'000'000)));
  }
}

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

}  // namespace

TargetRunResult performOnTarget(const PerformOptions& o, const TargetOptions& t,
                                const ProgressFn& progress) {
  TargetRunResult out;
  PerformResult& r = out.result;
  r.murml_path = o.murml_path;
  r.condition = study::toString(o.condition);
  r.forward_model = o.planner.use_forward_model;
  msgs::DdsSettings settings = msgs::DdsSettings::fromEnvironment();
  if (!t.robot.empty()) settings.partition = t.robot;
  if (t.domain >= 0) settings.domain_id = static_cast<std::uint32_t>(t.domain);
  if (!t.dds_config_uri.empty()) settings.config_uri = t.dds_config_uri;
  r.robot = "coverbal-target '" + settings.partition + "' over DDS";
  PreparedUtterance prepared = prepareUtterance(o, progress);
  const scheduler::PlannedUtterance& p = prepared.plan;
  r.utterance_text = prepared.text;
  r.warnings = prepared.warnings;
  r.adaptations = adaptationLines(p);
  r.audio_s = p.speech.durationMs() / 1000.0;
  r.pause_s = p.timing.total_pause_s;
  r.plan_end_s = p.end_s;
  r.frames = p.frames.size();
  r.chunks = p.chunks.size();
  r.command_lead_s = prepared.command_lead_s;
  r.out_dir = o.out_dir;
  std::error_code ec;
  fs::create_directories(r.out_dir, ec);
  if (ec || !fs::is_directory(r.out_dir))
    throw PerformError(r.out_dir + ": error: cannot create the output folder");
  auto file = [&](const std::string& role, const std::string& name) {
    r.files[role] = (fs::path(r.out_dir) / name).string();
    return r.files[role];
  };
  speech::writeWav(file("speech", "speech.wav"), p.speech.pcm, p.speech.sample_rate_hz);
  {
    std::ofstream f(file("timeline", "timeline.json"), std::ios::binary);
    f << scheduler::UtterancePlanner::timelineJson(p);
  }

  host::HostLink link(settings);
  if (progress) progress({"waiting for coverbal-target '" + settings.partition + "' on DDS", 0, 0});
  if (!link.waitForTarget(static_cast<std::int64_t>(t.wait_s * 1e9)))
    throw PerformError("coverbal perform: no coverbal-target on DDS partition '" +
                       settings.partition + "' (domain " + std::to_string(settings.domain_id) +
                       ") within " + std::to_string(t.wait_s) +
                       " s: start it, or check --robot/--domain");
  const std::uint64_t utterance_id = 1;
  const std::int64_t epoch_ns = speech::realtimeNowNs() + static_cast<std::int64_t>(t.lead_s * 1e9);
  if (!link.startUtterance(utterance_id, epoch_ns))
    throw PerformError("coverbal perform: the target did not acknowledge START in time");
  r.epoch_s = 0.0;

  // Audio from the same epoch, on its own thread (play() blocks until done).
  speech::PlaybackResult played;
  std::thread audio;
  if (t.play_audio) {
    speech::PlaybackOptions po;
    po.device = t.audio_device;
    audio = std::thread(
        [&] { played = speech::play(p.speech.pcm, p.speech.sample_rate_hz, epoch_ns, po); });
  }

  // Frames ahead of their plan time, never more than max_gap apart; joint states meanwhile.
  const model::RobotModel& robot = *prepared.robot;
  std::vector<double> t_plan;
  std::array<std::vector<Eigen::Vector3d>, 2> p_act;
  std::ofstream js(file("joint_states", "joint_states.csv"), std::ios::binary);
  js << "plan_time_s";
  for (const auto& j : robot.joints()) js << "," << j.name;
  js << "\n";
  std::vector<int> column;  // joint-state index → model joint
  std::uint8_t last_state = 255;
  std::optional<coverbal_msgs_ControllerStatus> last_status;
  auto drain = [&] {
    while (auto s = link.takeJointState()) {
      if (column.size() != s->name.size()) {
        column.clear();
        for (const auto& n : s->name) column.push_back(robot.jointIndex(n));
      }
      std::vector<double> q(static_cast<std::size_t>(robot.numJoints()), 0.0);
      for (std::size_t i = 0; i < s->name.size() && i < s->position_rad.size(); ++i)
        if (column[i] >= 0) q[static_cast<std::size_t>(column[i])] = s->position_rad[i];
      const double tp = 1e-9 * static_cast<double>(s->stamp_realtime_ns - epoch_ns);
      if (!t_plan.empty() && tp <= t_plan.back()) continue;
      t_plan.push_back(tp);
      js << tp;
      for (double v : q) js << "," << v;
      js << "\n";
      for (int side = 0; side < 2; ++side) {
        const model::ArmChain& c = robot.arm(static_cast<model::Side>(side));
        model::ArmJoints qa;
        for (int i = 0; i < model::kArmDof; ++i)
          qa[i] = q[static_cast<std::size_t>(c.joint_index[i])];
        model::ArmData d;
        model::forwardKinematics(c, qa, d);
        p_act[static_cast<std::size_t>(side)].push_back(d.X_WT.translation());
      }
    }
    while (auto st = link.takeStatus()) {
      if (st->supervisor_state != last_state) {
        r.supervisor_events.push_back(
            std::to_string(1e-9 * static_cast<double>(speech::realtimeNowNs() - epoch_ns)) +
            " s: " + (last_state == 255 ? "(start)" : supervisorName(last_state)) + " -> " +
            supervisorName(st->supervisor_state));
        last_state = st->supervisor_state;
      }
      last_status = *st;
    }
  };
  std::int64_t last_publish = speech::realtimeNowNs();
  for (const auto& f : p.frames) {
    const std::int64_t due =
        epoch_ns + f.plan_time_ns - static_cast<std::int64_t>(t.frame_lead_s * 1e9);
    const std::int64_t at =
        std::min(due, last_publish + static_cast<std::int64_t>(t.max_gap_s * 1e9));
    sleepUntilRealtime(at);
    if (!link.publishFrame(f))
      r.warnings.push_back("coverbal perform: a frame could not be published");
    last_publish = std::max(at, speech::realtimeNowNs());
    drain();
  }
  link.endUtterance(utterance_id);
  const std::int64_t end_ns = epoch_ns + static_cast<std::int64_t>((p.end_s + t.settle_s) * 1e9);
  while (speech::realtimeNowNs() < end_ns) {
    link.waitForJointState(10'000'000);
    drain();
    if (progress)
      progress({"simulate", 1e-9 * static_cast<double>(speech::realtimeNowNs() - epoch_ns),
                p.end_s + t.settle_s});
  }
  drain();
  js.close();
  if (audio.joinable()) audio.join();
  out.playback = played.message;
  if (t.play_audio && played.status != speech::PlaybackResult::Status::kPlayed)
    r.warnings.push_back("coverbal perform: audio: " + played.message);
  if (last_status) {
    const auto& s = *last_status;
    auto c = [&](const char* name, std::uint64_t v) {
      r.controller_counters.push_back(std::string(name) + "=" + std::to_string(v));
    };
    c("frames_received", s.frames_received);
    c("frames_accepted", s.frames_accepted);
    c("frames_rejected", s.frames_rejected);
    c("commands_rejected", s.commands_rejected);
    c("deadline_missed", s.deadline_missed);
    c("liveliness_lost", s.liveliness_lost);
    c("rt_ticks", s.rt_ticks);
    c("rt_overruns", s.rt_overruns);
    c("fault_kind", s.fault_kind);
  }
  r.controller = "target::Controller in coverbal-target (joint states over DDS, " +
                 std::to_string(t_plan.size()) + " samples)";
  r.trace_rows = t_plan.size();
  out.joint_states = t_plan.size();
  measureMotion(p, t_plan, p_act, o.onset, r);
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

}  // namespace coverbal::perform
