#include "target/dds/bridge.hpp"

#include <chrono>
#include <stdexcept>

#include "shared/msgs/idl/ros2_sensor_msgs.h"
#include "shared/msgs/topics.hpp"

namespace coverbal::target {
namespace {

std::int64_t monotonicNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

void bump(std::atomic<std::uint64_t>& c, std::uint64_t n = 1) {
  c.fetch_add(n, std::memory_order_relaxed);
}

constexpr int kTakeBatch = 8;

}  // namespace

Bridge::Bridge(BridgeConfig config, RtPort& port)
    : config_(std::move(config)), port_(port), participant_(config_.dds) {
  using msgs::check;
  if (config_.state_period_ns <= 0) throw std::runtime_error("bridge state period must be > 0 ns");
  if (config_.watchdog_deadlines < 1)
    throw std::runtime_error("bridge watchdog must be >= 1 deadline");
  if (static_cast<int>(config_.joint_names.size()) > kMaxStateJoints)
    throw std::runtime_error("bridge: " + std::to_string(config_.joint_names.size()) +
                             " joints, at most " + std::to_string(kMaxStateJoints) + " supported");
  const auto& timing = participant_.settings().timing;

  const msgs::QosPtr fq = msgs::frameReaderQos(timing);
  frame_reader_ =
      check(dds_create_reader(participant_.subscriber(),
                              participant_.topic(&coverbal_msgs_TaskFrame_desc, msgs::kFrameTopic),
                              fq.get(), nullptr),
            "DDS frame reader");
  const msgs::QosPtr cq = msgs::controlQos();
  control_reader_ = check(dds_create_reader(participant_.subscriber(),
                                            participant_.topic(&coverbal_msgs_UtteranceControl_desc,
                                                               msgs::kControlTopic),
                                            cq.get(), nullptr),
                          "DDS control reader");
  const msgs::QosPtr sq = msgs::statusQos();
  status_writer_ = check(dds_create_writer(participant_.publisher(),
                                           participant_.topic(&coverbal_msgs_ControllerStatus_desc,
                                                              msgs::kStatusTopic),
                                           sq.get(), nullptr),
                         "DDS status writer");
  const msgs::QosPtr jq = msgs::jointStateWriterQos();
  const dds_entity_t js_topic =
      participant_.topic(&sensor_msgs_msg_dds__JointState__desc, msgs::kJointStateTopic);
  joint_state_writer_ =
      check(dds_create_writer(participant_.publisher(), js_topic, jq.get(), nullptr),
            "DDS joint state writer");
  if (participant_.settings().joint_states_for_ros)
    ros_joint_state_writer_ =
        check(dds_create_writer(participant_.rosPublisher(), js_topic, jq.get(), nullptr),
              "DDS joint state writer (ROS 2)");

  // The reader thread wakes on data, on the frame reader's deadline and liveliness statuses, on
  // stop(), and at least every half deadline for the watchdog.
  check(dds_set_status_mask(frame_reader_, DDS_DATA_AVAILABLE_STATUS |
                                               DDS_REQUESTED_DEADLINE_MISSED_STATUS |
                                               DDS_LIVELINESS_CHANGED_STATUS),
        "DDS frame reader status mask");
  check(dds_set_status_mask(control_reader_, DDS_DATA_AVAILABLE_STATUS),
        "DDS control reader status mask");
  waitset_ = check(dds_create_waitset(participant_.handle()), "DDS waitset");
  wake_ = check(dds_create_guardcondition(participant_.handle()), "DDS guard condition");
  check(dds_waitset_attach(waitset_, frame_reader_, 0), "DDS waitset attach");
  check(dds_waitset_attach(waitset_, control_reader_, 0), "DDS waitset attach");
  check(dds_waitset_attach(waitset_, wake_, 0), "DDS waitset attach");

  names_ = config_.joint_names;
  for (auto& n : names_) name_ptrs_.push_back(n.data());
  position_.assign(kMaxStateJoints, 0.0);
  velocity_.assign(kMaxStateJoints, 0.0);
}

Bridge::~Bridge() {
  stop();
}

void Bridge::start() {
  if (running_.exchange(true)) return;
  reader_thread_ = std::thread([this] { readerLoop(); });
  state_thread_ = std::thread([this] { stateLoop(); });
}

void Bridge::stop() {
  if (!running_.exchange(false)) return;
  dds_set_guardcondition(wake_, true);
  if (reader_thread_.joinable()) reader_thread_.join();
  if (state_thread_.joinable()) state_thread_.join();
}

void Bridge::readerLoop() {
  const dds_duration_t wait_ns = participant_.settings().timing.frame_deadline_ns / 2;
  while (running_.load()) {
    dds_waitset_wait(waitset_, nullptr, 0, wait_ns);
    const std::int64_t now = monotonicNs();
    // Commands first: START reaches the target acknowledged before its first frame is sent
    // (HostLink::startUtterance), so taking commands first keeps START ahead of its frames.
    takeCommands();
    stream_began_ = false;
    takeFrames(now);
    checkStream(now);
  }
}

void Bridge::takeCommands() {
  coverbal_msgs_UtteranceControl samples[kTakeBatch];
  void* buf[kTakeBatch];
  dds_sample_info_t info[kTakeBatch];
  for (int i = 0; i < kTakeBatch; ++i) buf[i] = &samples[i];
  dds_return_t n;
  while ((n = dds_take(control_reader_, buf, info, kTakeBatch, kTakeBatch)) > 0) {
    for (int i = 0; i < n; ++i) {
      if (!info[i].valid_data) continue;
      bump(counters_.commands_received);
      msgs::UtteranceCommand cmd;
      if (msgs::fromMsg(samples[i], &cmd) != msgs::CommandCheck::kOk ||
          (cmd.kind == msgs::CommandKind::kStart && cmd.utterance_id == running_utterance_)) {
        bump(counters_.commands_rejected);
        continue;
      }
      if (!port_.pushCommand(cmd)) {
        bump(counters_.commands_rejected);
        continue;
      }
      switch (cmd.kind) {
        case msgs::CommandKind::kStart:
          running_utterance_ = cmd.utterance_id;
          stream_expected_ = true;
          have_sequence_ = false;
          stream_writer_ = 0;
          last_frame_ns_ = monotonicNs();
          break;
        case msgs::CommandKind::kEnd:
          if (cmd.utterance_id == running_utterance_) stream_expected_ = false;
          break;
        case msgs::CommandKind::kCancel:
          if (cmd.utterance_id != running_utterance_) break;
          [[fallthrough]];
        case msgs::CommandKind::kStop:
          running_utterance_ = 0;
          stream_expected_ = false;
          break;
        case msgs::CommandKind::kStreamTimeout:
          break;  // never from the wire
      }
    }
  }
}

void Bridge::takeFrames(std::int64_t now_ns) {
  coverbal_msgs_TaskFrame samples[kTakeBatch];
  void* buf[kTakeBatch];
  dds_sample_info_t info[kTakeBatch];
  for (int i = 0; i < kTakeBatch; ++i) buf[i] = &samples[i];
  dds_return_t n;
  while ((n = dds_take(frame_reader_, buf, info, kTakeBatch, kTakeBatch)) > 0) {
    for (int i = 0; i < n; ++i) {
      if (!info[i].valid_data) continue;
      bump(counters_.frames_received);
      frames::TaskFrame frame;
      const msgs::FrameCheck c = msgs::fromMsg(samples[i], config_.limits, &frame);
      RejectReason reason = RejectReason::kCount;
      if (c != msgs::FrameCheck::kOk) {
        reason = RejectReason::kMalformed;
        bump(counters_.frame_check[static_cast<std::size_t>(c)]);
      } else if (!isRunning(frame.utterance_id)) {
        reason = RejectReason::kNotRunning;
      } else if (have_sequence_ && frame.sequence <= last_sequence_) {
        reason = RejectReason::kOutOfOrder;
      } else if (!port_.pushFrame(frame)) {
        reason = RejectReason::kHandoffFull;
      }
      if (reason != RejectReason::kCount) {
        bump(counters_.frames_rejected);
        bump(counters_.rejected_by_reason[static_cast<std::size_t>(reason)]);
        continue;
      }
      bump(counters_.frames_accepted);
      if (!have_sequence_) stream_began_ = true;
      have_sequence_ = true;
      stream_writer_ = info[i].publication_handle;
      last_sequence_ = frame.sequence;
      last_frame_ns_ = now_ns;
    }
  }
}

bool Bridge::isRunning(std::uint64_t utterance_id) {
  if (utterance_id == running_utterance_) return true;
  // This frame's START was acknowledged before the frame was sent; if it arrived while this
  // pass was already past takeCommands, it is in the control reader now.
  takeCommands();
  return utterance_id == running_utterance_;
}

void Bridge::checkStream(std::int64_t now_ns) {
  bool timeout = false;
  dds_requested_deadline_missed_status_t dl;
  // A missed deadline or a lost writer ends the running utterance only once its stream has
  // begun, and a lost writer only if it is the one streaming it: after a host crash, the old
  // writer's deadline and lease expire seconds later, possibly after a restarted host's START,
  // whose stream they must not end. (START with no frame at all: the watchdog below.) A miss
  // read in the pass that took the stream's first frame happened before that frame (the
  // previous stream's silence, or the wait after START): it must not end the new stream.
  if (dds_get_requested_deadline_missed_status(frame_reader_, &dl) == DDS_RETCODE_OK &&
      dl.total_count_change > 0) {
    bump(counters_.deadline_missed, dl.total_count_change);
    if (have_sequence_ && !stream_began_) timeout = true;
  }
  dds_liveliness_changed_status_t lv;
  if (dds_get_liveliness_changed_status(frame_reader_, &lv) == DDS_RETCODE_OK) {
    if (lv.not_alive_count_change > 0) {
      bump(counters_.liveliness_lost, static_cast<std::uint64_t>(lv.not_alive_count_change));
      if (stream_writer_ != 0 && lv.last_publication_handle == stream_writer_) timeout = true;
    }
    if (lv.alive_count_change < 0 && lv.alive_count == 0) timeout = true;  // writer gone
  }
  const std::int64_t watchdog_ns =
      participant_.settings().timing.frame_deadline_ns * config_.watchdog_deadlines;
  if (stream_expected_ && now_ns - last_frame_ns_ > watchdog_ns) timeout = true;
  if (timeout && stream_expected_) raiseStreamTimeout();
}

void Bridge::raiseStreamTimeout() {
  msgs::UtteranceCommand cmd;
  cmd.kind = msgs::CommandKind::kStreamTimeout;
  cmd.utterance_id = running_utterance_;
  // The utterance is over for the bridge even if the RT loop's queue is full this instant: its
  // own stream timeout (frames running dry) stops it then.
  port_.pushCommand(cmd);
  bump(counters_.stream_timeouts);
  running_utterance_ = 0;
  stream_expected_ = false;
}

void Bridge::stateLoop() {
  RtState state;
  auto next = std::chrono::steady_clock::now();
  while (running_.load()) {
    next += std::chrono::nanoseconds(config_.state_period_ns);
    std::this_thread::sleep_until(next);
    if (port_.pollState(&state)) publishState(state);
  }
}

void Bridge::publishState(const RtState& s) {
  coverbal_msgs_ControllerStatus st{};
  st.stamp_realtime_ns = s.stamp_realtime_ns;
  st.supervisor_state = s.supervisor_state;
  st.utterance_id = s.utterance_id;
  st.last_sequence = s.last_sequence;
  st.plan_time_ns = s.plan_time_ns;
  st.frames_received = counters_.frames_received.load(std::memory_order_relaxed);
  st.frames_accepted = counters_.frames_accepted.load(std::memory_order_relaxed);
  st.frames_rejected = counters_.frames_rejected.load(std::memory_order_relaxed);
  st.commands_received = counters_.commands_received.load(std::memory_order_relaxed);
  st.commands_rejected = counters_.commands_rejected.load(std::memory_order_relaxed);
  st.deadline_missed = counters_.deadline_missed.load(std::memory_order_relaxed);
  st.liveliness_lost = counters_.liveliness_lost.load(std::memory_order_relaxed);
  st.rt_ticks = s.rt_ticks;
  st.rt_overruns = s.rt_overruns;
  st.fault_kind = s.fault_kind;
  st.fault_joint = s.fault_joint;
  st.first_frame_utterance_id = s.first_frame_utterance_id;
  st.first_frame_realtime_ns = s.first_frame_realtime_ns;
  st.first_frame_monotonic_ns = s.first_frame_monotonic_ns;
  dds_write(status_writer_, &st);

  const int n =
      s.num_joints < 0 ? 0 : (s.num_joints > kMaxStateJoints ? kMaxStateJoints : s.num_joints);
  for (int i = 0; i < n; ++i) {
    position_[static_cast<std::size_t>(i)] = s.q_rad[static_cast<std::size_t>(i)];
    velocity_[static_cast<std::size_t>(i)] = s.qd_rad_s[static_cast<std::size_t>(i)];
  }
  sensor_msgs_msg_dds__JointState_ js{};
  const std::int64_t stamp = s.stamp_realtime_ns < 0 ? 0 : s.stamp_realtime_ns;
  js.header.stamp.sec = static_cast<std::int32_t>(stamp / 1'000'000'000);
  js.header.stamp.nanosec = static_cast<std::uint32_t>(stamp % 1'000'000'000);
  js.header.frame_id = const_cast<char*>("");
  const bool named = static_cast<int>(names_.size()) == n;
  js.name._length = js.name._maximum = named ? static_cast<std::uint32_t>(n) : 0;
  js.name._buffer = named ? name_ptrs_.data() : nullptr;
  js.position._length = js.position._maximum = static_cast<std::uint32_t>(n);
  js.position._buffer = position_.data();
  js.velocity._length = js.velocity._maximum = static_cast<std::uint32_t>(n);
  js.velocity._buffer = velocity_.data();
  js.effort._length = js.effort._maximum = 0;
  js.effort._buffer = nullptr;
  dds_write(joint_state_writer_, &js);
  if (ros_joint_state_writer_ > 0) dds_write(ros_joint_state_writer_, &js);
  bump(counters_.states_published);
}

}  // namespace coverbal::target
