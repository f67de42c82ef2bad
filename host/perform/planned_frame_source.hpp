// The planner's frames as the sim harness's frame source (sim/harness/frame_source.hpp): the
// stream the host would publish over DDS, in plan-time order. When the last frame has been
// handed over, `on_end` runs once (the target's END command: the stream may now fall silent).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "shared/frames/task_frame.hpp"
#include "sim/harness/frame_source.hpp"

namespace coverbal::perform {

class PlannedFrameSource final : public sim::FrameSource {
 public:
  // `frames` must outlive the source.
  PlannedFrameSource(const std::vector<frames::TaskFrame>& frames, std::string description,
                     std::function<void()> on_end = {});
  std::string describe() const override { return description_; }
  bool next(frames::TaskFrame& out) override;

 private:
  const std::vector<frames::TaskFrame>& frames_;
  std::string description_;
  std::function<void()> on_end_;
  std::size_t index_ = 0;
  bool ended_ = false;
};

}  // namespace coverbal::perform
