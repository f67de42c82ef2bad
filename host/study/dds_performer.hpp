// The console's performer on a running coverbal-target over DDS (the real robot, or
// `coverbal-target --sim` / `--virtual-can`): `coverbal perform --target`'s run
// (host/perform/target_performer.hpp) for each triggered utterance, with the speech played live,
// in its own output folder under the session's (speech.wav, timeline.json, joint_states.csv,
// summary.json). Its sync errors are measured from the joint states the target reports.
//
// Abort: the target gets STOP at once (its supervisor decelerates every joint within its limits
// and holds), the live audio is cut, and the performer waits until the target reports holding:
// kAborted with the stop's outcome as the message; kFailed if the target did not report holding
// (the experimenter must check the robot).
#pragma once

#include <memory>
#include <string>

#include "host/perform/target_performer.hpp"
#include "host/scheduler/forward_model.hpp"
#include "host/study/performer.hpp"

namespace coverbal::study {

// out_parent: where each utterance's folder goes (created). The robot model is the reference one;
// `forward` its forward model's calibrated figures (calibrate::chooseCalibration).
std::unique_ptr<Performer> makeDdsPerformer(const std::string& out_parent,
                                            const perform::TargetOptions& target,
                                            const scheduler::ForwardModelConfig& forward = {});

}  // namespace coverbal::study
