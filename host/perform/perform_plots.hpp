// The perform run's plots, as SVG (svg_writer.hpp):
//  - wrists.svg, the paper's Fig. 8 view: for each arm the utterance moves, its wrist x, y and z
//    (W, m) over plan time, the plan (the motor plan at t − command lead, i.e. where the wrist is
//    meant to be at t) against the executed robot (the plant, from the trace), stroke phases
//    shaded, affiliate onsets and executed stroke onsets marked. Polylines: id
//    "actual-<l|r>-<x|y|z>" (one each) and "plan-<l|r>-<x|y|z>-<k>" (one per stretch in which
//    the plan commands the arm); data-points gives the number of points.
//  - timeline.svg, its Fig. 7 view: the words with their times, the chunks (and inserted
//    pauses), and each gesture's phases (preparation, stroke, hold, retraction or transition),
//    with affiliate and executed stroke onsets. Groups: id "words", "chunks", "gesture-<id>".
#pragma once

#include <string>
#include <vector>

#include "host/perform/perform_engine.hpp"
#include "host/perform/trace_series.hpp"
#include "host/scheduler/utterance_planner.hpp"

namespace coverbal::perform {

struct PlotInput {
  const scheduler::PlannedUtterance& plan;
  const TraceSeries& trace;
  const PerformResult& result;
  const std::vector<double>& t_plan_s;  // plan time of each trace row's actual sample
};

// The actual series' sample spacing in wrists.svg (s): every k-th trace row.
inline constexpr double kWristPlotSpacing_s = 0.01;

// Writes wrists.svg; returns the number of points of each actual series. Throws on I/O errors.
std::size_t writeWristPlot(const std::string& path, const PlotInput& in);
void writeTimelinePlot(const std::string& path, const PlotInput& in);

}  // namespace coverbal::perform
