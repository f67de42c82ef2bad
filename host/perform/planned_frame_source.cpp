#include "host/perform/planned_frame_source.hpp"

namespace coverbal::perform {

PlannedFrameSource::PlannedFrameSource(const std::vector<frames::TaskFrame>& frames,
                                       std::string description)
    : frames_(frames), description_(std::move(description)) {}

bool PlannedFrameSource::next(frames::TaskFrame& out) {
  if (index_ >= frames_.size()) return false;
  out = frames_[index_++];
  return true;
}

}  // namespace coverbal::perform
