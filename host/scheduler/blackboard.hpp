// A chunk's blackboard: ACE's life cycle of one chunk (an intonation phrase plus at most one
// gesture phrase), as Salem et al. (2012, Fig. 4) carry it over to the robot:
//   InPrep → Pending → Lurking → Activated → Executing → Subsiding → Done; Cancelled from any
//   state.
// InPrep: being planned (chunk n+1 while chunk n executes); Pending: its speech and motor
// programs are ready; Lurking: waiting for its start; Activated: its first command or word has
// gone out; Executing: its preparation is confirmed on track (or its speech runs); Subsiding: its
// speech has ended and its stroke has been measured, the hold or retraction may go on; Done. Every
// transition is logged with its plan time (s) and why, so the timeline shows when each happened.
#pragma once

#include <string>
#include <vector>

namespace coverbal::scheduler {

enum class ChunkState {
  kInPrep,
  kPending,
  kLurking,
  kActivated,
  kExecuting,
  kSubsiding,
  kDone,
  kCancelled
};

const char* toString(ChunkState s);

struct Transition {
  double time_s = 0.0;  // plan time
  ChunkState from = ChunkState::kInPrep;
  ChunkState to = ChunkState::kInPrep;
  std::string why;
};

class Blackboard {
 public:
  explicit Blackboard(int chunk_index, double created_s = 0.0);

  int chunk() const { return chunk_; }
  ChunkState state() const { return state_; }
  const std::vector<Transition>& log() const { return log_; }
  bool finished() const { return state_ == ChunkState::kDone || state_ == ChunkState::kCancelled; }

  // The legal forward steps; each throws std::logic_error when called from the wrong state (a
  // scheduler bug, never user input), so an illegal sequence cannot pass silently. A step may
  // not go back in time either (same error).
  void planned(double t_s, std::string why = "planned");           // InPrep → Pending
  void lurking(double t_s, std::string why = "waiting to start");  // Pending → Lurking
  void activated(double t_s, std::string why = "started");         // Lurking → Activated
  void executing(double t_s, std::string why = "on track");        // Activated → Executing
  void subsiding(double t_s, std::string why = "speech done");     // Executing → Subsiding
  void done(double t_s, std::string why = "done");                 // Subsiding → Done
  // Any unfinished state → Cancelled (interrupt / cancel / stop). Returns false if it had already
  // finished (nothing to do).
  bool cancel(double t_s, std::string why);

 private:
  void go(ChunkState expected, ChunkState to, double t_s, std::string why);
  int chunk_;
  ChunkState state_ = ChunkState::kInPrep;
  std::vector<Transition> log_;
};

}  // namespace coverbal::scheduler
