// What the console's performers on the `coverbal perform` engine (sim_performer.hpp,
// dds_performer.hpp) share: every triggered utterance gets its own folder under the session's,
// named by its UTC start (a resumed session never overwrites one), holding the MURML text as the
// console conditioned it and the engine's output; the engine's measurements become the console's
// result (measured sync: executed stroke onset minus affiliate onset).
#pragma once

#include <functional>
#include <optional>
#include <string>

#include "host/perform/perform_engine.hpp"
#include "host/study/performer.hpp"

namespace coverbal::study {

// Creates out_parent/<UTC stamp>-<count>-<utterance id>/ with utterance.murml (req.murml) and
// returns the engine's options for it: that file, that folder, the request's bindings, and the
// congruent condition (the console has applied the session's own). Throws std::runtime_error.
perform::PerformOptions prepareUtteranceFolder(const std::string& out_parent, int count,
                                               const PerformRequest& req);

// Performer::perform's frame for the engine's performers: a result whose sync is measured, the
// utterance's folder prepared (prepareUtteranceFolder, out.output_dir), then `body` with its
// options; an exception from either makes the result kFailed with its message.
PerformResult performInFolder(
    const std::string& out_parent, int count, const PerformRequest& req,
    const std::function<void(const perform::PerformOptions&, PerformResult&)>& body);

// Fills out's duration, measured sync errors (a gesture without an executed stroke onset is a
// warning saying why), warnings, output folder and supervisor events from the engine's result.
// stopped_at_s: the run was stopped at that plan time (s): the duration ends there, and gestures
// whose stroke was planned later are listed as not reached rather than as missed.
void takeMeasurements(const perform::PerformResult& r, PerformResult& out,
                      std::optional<double> stopped_at_s = std::nullopt);

// The engine's progress as the console shows it: every stage once ("simulate" only the first
// time), to req.progress.
perform::ProgressFn forwardProgress(const PerformRequest& req);

}  // namespace coverbal::study
