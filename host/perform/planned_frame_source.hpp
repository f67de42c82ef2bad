// The planner's frames as the sim harness's frame source (sim/harness/frame_source.hpp): the
// stream the host would publish over DDS, in plan-time order. (When it is exhausted the harness
// tells the controller: SimController::endOfStream, the host's END.)
#pragma once

#include <string>
#include <vector>

#include "shared/frames/task_frame.hpp"
#include "sim/harness/frame_source.hpp"

namespace coverbal::perform {

class PlannedFrameSource final : public sim::FrameSource {
 public:
  // `frames` must outlive the source.
  PlannedFrameSource(const std::vector<frames::TaskFrame>& frames, std::string description);
  std::string describe() const override { return description_; }
  bool next(frames::TaskFrame& out) override;

 private:
  const std::vector<frames::TaskFrame>& frames_;
  std::string description_;
  std::size_t index_ = 0;
};

}  // namespace coverbal::perform
