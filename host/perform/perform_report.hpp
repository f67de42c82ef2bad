// The perform summary: printed for a person (summaryText) or as JSON (summaryJson, also written
// to summary.json). Per gesture: affiliate onset, planned stroke onset, executed stroke onset
// (see stroke_onset.hpp for its definition) and the error executed − planned, in ms; a missed
// onset is null with the reason. Then wrist tracking error (RMS, max), limit events, supervisor
// events and where the files are.
#pragma once

#include <string>

#include "host/perform/perform_engine.hpp"

namespace coverbal::perform {

// The ±bound (s) the executed stroke onset must meet (the scheduler's sync bound, issue #9).
inline constexpr double kStrokeOnsetBound_s = 0.020;

std::string summaryText(const PerformResult& r);
std::string summaryJson(const PerformResult& r);

// Every gesture moving an arm has an executed stroke onset within ±bound of its planned one.
bool strokeOnsetsWithinBound(const PerformResult& r, double bound_s = kStrokeOnsetBound_s);

}  // namespace coverbal::perform
