#include "host/scheduler/blackboard.hpp"

#include <stdexcept>
#include <utility>

namespace coverbal::scheduler {

const char* toString(ChunkState s) {
  switch (s) {
    case ChunkState::kInPrep:
      return "InPrep";
    case ChunkState::kPending:
      return "Pending";
    case ChunkState::kLurking:
      return "Lurking";
    case ChunkState::kActivated:
      return "Activated";
    case ChunkState::kExecuting:
      return "Executing";
    case ChunkState::kSubsiding:
      return "Subsiding";
    case ChunkState::kDone:
      return "Done";
    case ChunkState::kCancelled:
      return "Cancelled";
  }
  return "?";
}

Blackboard::Blackboard(int chunk_index, double created_s) : chunk_(chunk_index) {
  log_.push_back({created_s, ChunkState::kInPrep, ChunkState::kInPrep, "created"});
}

void Blackboard::go(ChunkState expected, ChunkState to, double t_s, std::string why) {
  if (state_ != expected)
    throw std::logic_error(std::string("chunk ") + std::to_string(chunk_) + ": cannot go to " +
                           toString(to) + " from " + toString(state_) + " (expected " +
                           toString(expected) + ")");
  if (!(t_s >= log_.back().time_s))
    throw std::logic_error(std::string("chunk ") + std::to_string(chunk_) + ": " + toString(to) +
                           " at " + std::to_string(t_s) + " s is before its last change at " +
                           std::to_string(log_.back().time_s) + " s");
  log_.push_back({t_s, state_, to, std::move(why)});
  state_ = to;
}

void Blackboard::planned(double t_s, std::string why) {
  go(ChunkState::kInPrep, ChunkState::kPending, t_s, std::move(why));
}
void Blackboard::lurking(double t_s, std::string why) {
  go(ChunkState::kPending, ChunkState::kLurking, t_s, std::move(why));
}
void Blackboard::activated(double t_s, std::string why) {
  go(ChunkState::kLurking, ChunkState::kActivated, t_s, std::move(why));
}
void Blackboard::executing(double t_s, std::string why) {
  go(ChunkState::kActivated, ChunkState::kExecuting, t_s, std::move(why));
}
void Blackboard::subsiding(double t_s, std::string why) {
  go(ChunkState::kExecuting, ChunkState::kSubsiding, t_s, std::move(why));
}
void Blackboard::done(double t_s, std::string why) {
  go(ChunkState::kSubsiding, ChunkState::kDone, t_s, std::move(why));
}

bool Blackboard::cancel(double t_s, std::string why) {
  if (finished()) return false;
  log_.push_back({t_s, state_, ChunkState::kCancelled, std::move(why)});
  state_ = ChunkState::kCancelled;
  return true;
}

}  // namespace coverbal::scheduler
