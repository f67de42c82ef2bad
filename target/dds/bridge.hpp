// The target's DDS bridge. Two non-RT threads:
//  - reader: waits on the frame and control readers; takes samples, validates them
//    (msgs::fromMsg, plus ordering: frames only for the running utterance, sequence strictly
//    increasing) and hands what passes to the RT loop through RtPort; rejected samples are
//    counted and never reach the RT loop. It turns a missed frame deadline, a frame writer that
//    loses liveliness, or a stream that goes silent (watchdog) during an utterance into a
//    kStreamTimeout command: the supervisor stops safely and the next START (from any host,
//    e.g. a restarted one) is accepted.
//  - state: polls the RT loop's state mailbox and publishes rt/coverbal/status and
//    rt/joint_states (sensor_msgs/JointState, for ROS 2).
// Construction and start() throw std::runtime_error on set-up errors; after start() nothing throws.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "shared/msgs/frame_msg.hpp"
#include "shared/msgs/participant.hpp"
#include "target/dds/rt_port.hpp"

namespace coverbal::target {

struct BridgeConfig {
  msgs::DdsSettings dds;
  msgs::FrameLimits limits;
  std::vector<std::string> joint_names;       // RobotModel::joints() order; published in JointState
  std::int64_t state_period_ns = 10'000'000;  // joint state / status rate: 100 Hz
  // Silence on the frame stream of a running utterance after which the bridge raises the stream
  // timeout itself, should DDS's deadline not fire (e.g. START and no frame at all); multiple of
  // the frame deadline.
  int watchdog_deadlines = 3;
};

enum class RejectReason : std::uint8_t {
  kMalformed = 0,  // msgs::fromMsg failed (see frame_check counts)
  kNotRunning,     // frame for an utterance that is not running (never started, ended, timed out)
  kOutOfOrder,     // sequence not above the last accepted one
  kHandoffFull,    // RT loop's handoff full
  kCount
};

// Monotonic counters since start; readable from any thread.
struct BridgeCounters {
  std::atomic<std::uint64_t> frames_received{0};
  std::atomic<std::uint64_t> frames_accepted{0};
  std::atomic<std::uint64_t> frames_rejected{0};
  std::array<std::atomic<std::uint64_t>, static_cast<int>(RejectReason::kCount)>
      rejected_by_reason{};
  std::array<std::atomic<std::uint64_t>, 16> frame_check{};  // index msgs::FrameCheck
  std::atomic<std::uint64_t> commands_received{0};
  std::atomic<std::uint64_t> commands_rejected{0};
  std::atomic<std::uint64_t> deadline_missed{0};
  std::atomic<std::uint64_t> liveliness_lost{0};
  std::atomic<std::uint64_t> stream_timeouts{0};  // kStreamTimeout commands raised
  std::atomic<std::uint64_t> states_published{0};
};

class Bridge {
 public:
  Bridge(BridgeConfig config, RtPort& port);
  ~Bridge();  // stops the threads
  Bridge(const Bridge&) = delete;
  Bridge& operator=(const Bridge&) = delete;

  void start();
  void stop();
  const BridgeCounters& counters() const { return counters_; }
  msgs::Participant& participant() { return participant_; }

 private:
  void readerLoop();
  void stateLoop();
  void takeCommands();
  void takeFrames(std::int64_t now_ns);
  bool isRunning(std::uint64_t utterance_id);
  void checkStream(std::int64_t now_ns);
  void raiseStreamTimeout();
  void publishState(const RtState& s);

  BridgeConfig config_;
  RtPort& port_;
  msgs::Participant participant_;
  dds_entity_t frame_reader_ = 0;
  dds_entity_t control_reader_ = 0;
  dds_entity_t status_writer_ = 0;
  dds_entity_t joint_state_writer_ = 0;
  dds_entity_t ros_joint_state_writer_ = 0;  // default partition, 0 when not wanted
  dds_entity_t waitset_ = 0;
  dds_entity_t wake_ = 0;  // guard condition: stop()

  // Reader-thread state.
  std::uint64_t running_utterance_ = 0;  // 0: none; frames of this utterance are accepted
  bool stream_expected_ = false;         // silence on the stream is a timeout (START..END)
  bool have_sequence_ = false;
  bool stream_began_ = false;  // this pass took the running stream's first frame
  std::uint32_t last_sequence_ = 0;
  std::int64_t last_frame_ns_ = 0;           // monotonic time of the last accepted frame (or START)
  dds_instance_handle_t stream_writer_ = 0;  // writer of the running stream's frames, 0: none yet

  // State-thread buffers, preallocated: the JointState sample points into them.
  std::vector<std::string> names_;
  std::vector<char*> name_ptrs_;
  std::vector<double> position_, velocity_;

  BridgeCounters counters_;
  std::atomic<bool> running_{false};
  std::thread reader_thread_;
  std::thread state_thread_;
};

}  // namespace coverbal::target
