#include "host/perform/planned_frame_source.hpp"

namespace coverbal::perform {

PlannedFrameSource::PlannedFrameSource(const std::vector<frames::TaskFrame>& frames,
                                       std::string description, std::function<void()> on_end)
    : frames_(frames), description_(std::move(description)), on_end_(std::move(on_end)) {}

bool PlannedFrameSource::next(frames::TaskFrame& out) {
  if (index_ < frames_.size()) {
    out = frames_[index_++];
    return true;
  }
  if (!ended_) {
    ended_ = true;
    if (on_end_) on_end_();
  }
  return false;
}

}  // namespace coverbal::perform
