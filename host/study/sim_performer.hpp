// The console's performer on the simulated robot: `coverbal perform`'s engine (host/perform) for
// each triggered utterance, in its own output folder (speech.wav, trace.csv, plots, summary.json)
// under the session's folder. Its sync errors are measured: executed stroke onset (from the
// simulated wrists) minus affiliate onset.
#pragma once

#include <memory>
#include <string>

#include "host/scheduler/forward_model.hpp"
#include "host/study/performer.hpp"

namespace coverbal::study {

// out_parent: where each utterance's folder goes (created). The robot is the reference one;
// `forward` its forward model's calibrated figures (calibrate::chooseCalibration).
std::unique_ptr<Performer> makeSimPerformer(const std::string& out_parent,
                                            const scheduler::ForwardModelConfig& forward = {});

}  // namespace coverbal::study
