#include "host/perform/perform_plots.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "host/perform/svg_writer.hpp"

namespace coverbal::perform {

namespace {

constexpr const char* kPlanColour = "#1f5fbf";
constexpr const char* kActualColour = "#d62728";
constexpr const char* kStrokeColour = "#ff9f1c";
constexpr const char* kHoldColour = "#ffd97a";
constexpr const char* kPrepColour = "#8fb8e8";
constexpr const char* kRetractColour = "#9fd39f";
constexpr const char* kAffiliateColour = "#2a9d3a";
constexpr const char* kOnsetColour = "#7b2cbf";

std::string seconds(double t) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", t);
  return b;
}

bool movesArm(const GestureOutcome& g, int side) {
  for (const auto& a : g.arms)
    if (a.side == side) return true;
  return false;
}

// The x axis (plan time, s) at the bottom of a panel, with grid lines.
void timeAxis(SvgDocument& svg, const LinearScale& x, double y_top, double y_bottom, bool labels) {
  const auto ticks = niceTicks(x.d0, x.d1, 10);
  const double step = ticks.size() > 1 ? ticks[1] - ticks[0] : 1.0;
  for (double t : ticks) {
    svg.line(x(t), y_top, x(t), y_bottom, {"#e3e3e3", "none", 1.0});
    svg.line(x(t), y_bottom, x(t), y_bottom + 4, {"#444", "none", 1.0});
    if (labels)
      svg.text(x(t), y_bottom + 16, tickLabel(t, step), 10, SvgDocument::Anchor::kMiddle, "#444");
  }
  svg.line(x.r0, y_bottom, x.r1, y_bottom, {"#444", "none", 1.0});
}

void legendEntry(SvgDocument& svg, double& x, double y, const Style& s, bool box,
                 const std::string& label) {
  if (box)
    svg.rect(x, y - 9, 18, 10, s);
  else
    svg.line(x, y - 4, x + 18, y - 4, s);
  svg.text(x + 23, y, label, 11);
  x += 30 + 6.5 * static_cast<double>(label.size());
}

}  // namespace

std::size_t writeWristPlot(const std::string& path, const PlotInput& in) {
  const PerformResult& r = in.result;
  const TraceSeries& ts = in.trace;
  const double lead = r.command_lead_s;
  // Arms to show: those a gesture moves, else those the plan ever commands.
  std::vector<int> sides;
  for (int s = 0; s < 2; ++s) {
    bool used = false;
    for (const auto& g : r.gestures) used |= movesArm(g, s);
    for (const auto& te : r.tracking) used |= te.side == s;
    if (used) sides.push_back(s);
  }
  // Rows of the actual series: every k-th trace row inside the plot's time span.
  const double period_s = 1e-9 * static_cast<double>(ts.control_period_ns);
  const std::size_t k = std::max<std::size_t>(
      1, static_cast<std::size_t>(std::llround(kWristPlotSpacing_s / period_s)));
  const double t0 = in.t_plan_s.empty() ? 0.0 : std::max(in.t_plan_s.front(), -0.2);
  const double t1 = in.t_plan_s.empty() ? 1.0 : in.t_plan_s.back();
  std::vector<std::size_t> rows;
  for (std::size_t i = 0; i < in.t_plan_s.size(); i += k)
    if (in.t_plan_s[i] >= t0 && in.t_plan_s[i] <= t1) rows.push_back(i);

  const double left = 78, right = 24, top = 74, panel_h = 140, gap = 42;
  const double width = std::max(900.0, 160.0 + 260.0 * (t1 - t0));
  const double panels = 3.0 * static_cast<double>(std::max<std::size_t>(1, sides.size()));
  const double height = top + panels * (panel_h + gap) + 20;
  SvgDocument svg(width, height, "Wrist positions: plan against executed robot — " + r.murml_path);
  svg.text(left, 22,
           "Wrist position, plan vs executed robot (" + r.murml_path + ", " + r.condition +
               (r.forward_model ? ", forward model" : ", no forward model") + ")",
           15, SvgDocument::Anchor::kStart, "#111", 0.0, true);
  {
    double lx = left;
    const double ly = 46;
    legendEntry(svg, lx, ly, {kPlanColour, "none", 2.0}, false, "plan");
    legendEntry(svg, lx, ly, {kActualColour, "none", 1.6}, false, "executed (sim plant)");
    legendEntry(svg, lx, ly, {"none", kStrokeColour, 1.0, 0.35}, true, "stroke");
    legendEntry(svg, lx, ly, {"none", kHoldColour, 1.0, 0.45}, true, "post-stroke hold");
    legendEntry(svg, lx, ly, {kAffiliateColour, "none", 1.4, 1.0, "5 3"}, false, "affiliate onset");
    legendEntry(svg, lx, ly, {kOnsetColour, "none", 1.4}, false, "executed stroke onset");
  }
  if (sides.empty())
    svg.text(left, top + 30, "No arm moves in this utterance (nothing to plot).", 13);
  const LinearScale x{t0, t1, left, width - right};
  const char* axis_name[3] = {"x", "y", "z"};
  const char* axis_long[3] = {"x (forward)", "y (left)", "z (up)"};
  std::size_t panel = 0;
  std::size_t actual_points = 0;
  motor::PlanSample ps;
  for (int side : sides) {
    const std::string sname = side == 0 ? "l" : "r";
    // The plan at each plotted row (executed time t → plan at t − lead), with activity.
    std::vector<std::array<double, 3>> plan_p(rows.size());
    std::vector<char> plan_active(rows.size());
    for (std::size_t n = 0; n < rows.size(); ++n) {
      const double t = in.t_plan_s[rows[n]];
      in.plan.motion.evaluate(t - lead, ps);
      const auto& a = ps.arm[static_cast<std::size_t>(side)];
      plan_active[n] = a.active && t - lead >= in.plan.motion.startTime() &&
                       t - lead <= in.plan.motion.endTime();
      for (int i = 0; i < 3; ++i) plan_p[n][static_cast<std::size_t>(i)] = a.p_WH[i];
    }
    for (int axis = 0; axis < 3; ++axis, ++panel) {
      const double y_top = top + static_cast<double>(panel) * (panel_h + gap);
      const double y_bottom = y_top + panel_h;
      double lo = std::numeric_limits<double>::infinity(), hi = -lo;
      for (std::size_t n = 0; n < rows.size(); ++n) {
        const double a = ts.p_act_W[static_cast<std::size_t>(side)][rows[n]][axis];
        lo = std::min(lo, a), hi = std::max(hi, a);
        if (plan_active[n]) {
          lo = std::min(lo, plan_p[n][static_cast<std::size_t>(axis)]);
          hi = std::max(hi, plan_p[n][static_cast<std::size_t>(axis)]);
        }
      }
      if (!std::isfinite(lo)) lo = 0.0, hi = 1.0;
      const double mid = 0.5 * (lo + hi);
      const double span = std::max(0.02, (hi - lo) * 1.15);
      const LinearScale y{mid - 0.5 * span, mid + 0.5 * span, y_bottom, y_top};
      svg.beginGroup("panel-" + sname + "-" + axis_name[axis]);
      // Shading: strokes and holds of the gestures moving this arm.
      for (const auto& g : r.gestures) {
        if (!movesArm(g, side)) continue;
        const double s0 = std::clamp(g.planned_stroke_onset_s, t0, t1);
        const double s1 = std::clamp(g.stroke_end_s, t0, t1);
        const double h1 = std::clamp(g.hold_end_s, t0, t1);
        // A static posture's stroke is an instant: drawn 3 px wide so it shows.
        svg.rect(x(s0), y_top, std::max(3.0, x(s1) - x(s0)), panel_h,
                 {"none", kStrokeColour, 1.0, 0.35}, "stroke of " + g.id);
        if (h1 > s1)
          svg.rect(x(s1), y_top, x(h1) - x(s1), panel_h, {"none", kHoldColour, 1.0, 0.45},
                   "post-stroke hold of " + g.id);
      }
      timeAxis(svg, x, y_top, y_bottom, true);
      const auto yt = niceTicks(y.d0, y.d1, 5);
      const double ystep = yt.size() > 1 ? yt[1] - yt[0] : 0.01;
      for (double v : yt) {
        svg.line(left - 4, y(v), left, y(v), {"#444", "none", 1.0});
        svg.text(left - 7, y(v) + 3.5, tickLabel(v, ystep), 10, SvgDocument::Anchor::kEnd, "#444");
      }
      svg.line(left, y_top, left, y_bottom, {"#444", "none", 1.0});
      svg.text(18, 0.5 * (y_top + y_bottom),
               std::string(side == 0 ? "left" : "right") + " wrist " + axis_long[axis] + " (m)", 11,
               SvgDocument::Anchor::kMiddle, "#222", -90.0);
      if (axis == 2)
        svg.text(0.5 * (x.r0 + x.r1), y_bottom + 32, "plan time (s; 0 = start of the audio)", 11,
                 SvgDocument::Anchor::kMiddle);
      // Plan, in stretches where it commands the arm.
      int seg = 0;
      std::vector<std::pair<double, double>> pts;
      auto flush = [&] {
        if (pts.size() >= 2)
          svg.polyline("plan-" + sname + "-" + axis_name[axis] + "-" + std::to_string(seg++), pts,
                       {kPlanColour, "none", 2.0});
        pts.clear();
      };
      for (std::size_t n = 0; n < rows.size(); ++n) {
        if (!plan_active[n]) {
          flush();
          continue;
        }
        pts.emplace_back(x(in.t_plan_s[rows[n]]), y(plan_p[n][static_cast<std::size_t>(axis)]));
      }
      flush();
      for (std::size_t n : rows)
        pts.emplace_back(x(in.t_plan_s[n]), y(ts.p_act_W[static_cast<std::size_t>(side)][n][axis]));
      actual_points = pts.size();
      svg.polyline(std::string("actual-") + sname + "-" + axis_name[axis], pts,
                   {kActualColour, "none", 1.6});
      pts.clear();
      for (const auto& g : r.gestures) {
        if (!movesArm(g, side)) continue;
        const double ta = g.affiliate_onset_s;
        if (ta >= t0 && ta <= t1)
          svg.line(x(ta), y_top, x(ta), y_bottom, {kAffiliateColour, "none", 1.4, 1.0, "5 3"});
        for (const auto& a : g.arms)
          if (a.side == side && a.measured.onset_s && *a.measured.onset_s >= t0 &&
              *a.measured.onset_s <= t1) {
            const double te = *a.measured.onset_s;
            svg.line(x(te), y_top, x(te), y_bottom, {kOnsetColour, "none", 1.4});
          }
        svg.text(x(std::clamp(g.planned_stroke_onset_s, t0, t1)) + 3, y_top + 12, g.id, 10,
                 SvgDocument::Anchor::kStart, "#7a4a00");
      }
      svg.endGroup();
    }
  }
  svg.save(path);
  return actual_points;
}

void writeTimelinePlot(const std::string& path, const PlotInput& in) {
  const scheduler::PlannedUtterance& p = in.plan;
  const PerformResult& r = in.result;
  double t0 = 0.0, t1 = std::max(p.end_s, p.speech.durationMs() / 1000.0);
  for (const auto& g : p.gestures)
    t0 = std::min(t0, g.phases.preparation_start_s - g.command_lead_s);
  t0 = std::floor(t0 * 10.0) / 10.0;
  t1 = std::ceil(t1 * 10.0 + 1e-9) / 10.0;
  const double left = 130, right = 24, top = 70, row_h = 34, row_gap = 14;
  const double px_per_s = std::max(280.0, 880.0 / std::max(0.1, t1 - t0));
  const double width = left + right + px_per_s * (t1 - t0);
  const double rows = 2.0 + static_cast<double>(p.gestures.size());
  const double words_extra = 16;  // word start times under the word row
  const double height = top + rows * (row_h + row_gap) + words_extra + 60;
  SvgDocument svg(width, height, "Timeline: words, chunks, gesture phases — " + r.murml_path);
  svg.text(left, 22, "Timeline of " + r.murml_path + " (" + r.condition + ")", 15,
           SvgDocument::Anchor::kStart, "#111", 0.0, true);
  {
    double lx = left;
    const double ly = 46;
    legendEntry(svg, lx, ly, {"none", kPrepColour}, true, "preparation");
    legendEntry(svg, lx, ly, {"none", kStrokeColour}, true, "stroke");
    legendEntry(svg, lx, ly, {"none", kHoldColour}, true, "hold");
    legendEntry(svg, lx, ly, {"none", kRetractColour}, true, "retraction / transition");
    legendEntry(svg, lx, ly, {kAffiliateColour, "none", 1.4, 1.0, "5 3"}, false, "affiliate onset");
    legendEntry(svg, lx, ly, {kOnsetColour, "none", 2.0}, false, "executed stroke onset");
  }
  const LinearScale x{t0, t1, left, width - right};
  const double y_words = top;
  const double y_chunks = top + row_h + row_gap + words_extra;
  const double y_bottom = y_chunks + (rows - 1.0) * (row_h + row_gap) - row_gap;
  timeAxis(svg, x, top - 6, y_bottom + 6, true);
  svg.text(0.5 * (x.r0 + x.r1), y_bottom + 40, "plan time (s; 0 = start of the audio)", 11,
           SvgDocument::Anchor::kMiddle);
  // Words.
  svg.text(left - 10, y_words + row_h * 0.6, "words", 12, SvgDocument::Anchor::kEnd, "#222", 0,
           true);
  svg.beginGroup("words");
  for (const auto& w : p.speech.words) {
    const double b = w.time.begin_ms / 1000.0, e = w.time.end_ms / 1000.0;
    svg.rect(x(b), y_words, x(e) - x(b), row_h, {"#7a7a7a", "#f1f1f1", 0.8},
             w.text + " " + seconds(b) + "–" + seconds(e) + " s");
    const double size =
        std::clamp((x(e) - x(b)) / (0.62 * std::max<std::size_t>(1, w.text.size())), 8.0, 12.0);
    svg.text(0.5 * (x(b) + x(e)), y_words + row_h * 0.62, w.text, size,
             SvgDocument::Anchor::kMiddle);
    svg.text(x(b) + 1, y_words + row_h + 11, seconds(b), 8, SvgDocument::Anchor::kStart, "#666");
  }
  svg.endGroup();
  // Chunks and pauses.
  svg.text(left - 10, y_chunks + row_h * 0.6, "chunks", 12, SvgDocument::Anchor::kEnd, "#222", 0,
           true);
  svg.beginGroup("chunks");
  for (std::size_t c = 0; c < p.chunks.size(); ++c) {
    const auto& t = p.timing.chunks[c];
    if (t.pause_before_s > 0.0)
      svg.rect(x(t.speech_start_s - t.pause_before_s), y_chunks,
               x(t.speech_start_s) - x(t.speech_start_s - t.pause_before_s), row_h,
               {"#999", "#dddddd", 0.8, 1.0, "3 2"},
               "pause inserted before chunk " + std::to_string(c) + ": " +
                   seconds(t.pause_before_s) + " s");
    if (t.pause_before_s > 0.0 && x(t.speech_start_s) - x(t.speech_start_s - t.pause_before_s) > 70)
      svg.text(x(t.speech_start_s - t.pause_before_s) + 4, y_chunks + row_h * 0.62,
               "pause " + seconds(t.pause_before_s) + " s", 10, SvgDocument::Anchor::kStart,
               "#555");
    svg.rect(x(t.speech_start_s), y_chunks, x(t.speech_end_s) - x(t.speech_start_s), row_h,
             {"#555", c % 2 ? "#e8eef8" : "#dfe8f5", 1.0},
             "chunk " + std::to_string(c) + " " + seconds(t.speech_start_s) + "–" +
                 seconds(t.speech_end_s) + " s");
    svg.text(x(t.speech_start_s) + 4, y_chunks + row_h * 0.62,
             "chunk " + std::to_string(c) + (t.pause_before_s > 0.0 ? " (after pause)" : ""), 11);
  }
  svg.endGroup();
  // Gestures.
  for (std::size_t gi = 0; gi < p.gestures.size(); ++gi) {
    const auto& g = p.gestures[gi];
    const auto& ph = g.phases;
    const double y = y_chunks + static_cast<double>(gi + 1) * (row_h + row_gap);
    svg.text(left - 10, y + row_h * 0.45, g.id, 12, SvgDocument::Anchor::kEnd, "#222", 0, true);
    const GestureOutcome* out = gi < r.gestures.size() ? &r.gestures[gi] : nullptr;
    if (out)
      svg.text(left - 10, y + row_h * 0.45 + 13, out->effectors, 9, SvgDocument::Anchor::kEnd,
               "#555");
    svg.beginGroup("gesture-" + g.id);
    auto phase = [&](double a, double b, const char* colour, const std::string& name) {
      if (b < a || (b == a && name != "stroke")) return;
      // A static posture's stroke is an instant: drawn 3 px wide so it shows.
      svg.rect(x(a), y, std::max(x(b) - x(a), 3.0), row_h, {"#555", colour, 0.8},
               name + " " + seconds(a) + "–" + seconds(b) + " s");
      if (x(b) - x(a) > 6.5 * static_cast<double>(name.size()) + 6)
        svg.text(0.5 * (x(a) + x(b)), y + row_h * 0.62, name, 10, SvgDocument::Anchor::kMiddle);
    };
    phase(ph.preparation_start_s, ph.stroke_start_s, kPrepColour, "preparation");
    phase(ph.stroke_start_s, ph.stroke_end_s, kStrokeColour, "stroke");
    phase(ph.stroke_end_s, ph.hold_end_s, kHoldColour, "hold");
    phase(ph.hold_end_s, ph.retraction_end_s, kRetractColour,
          ph.retracts ? "retraction" : "transition");
    svg.endGroup();
    svg.line(x(ph.affiliate_onset_s), y_words, x(ph.affiliate_onset_s), y + row_h,
             {kAffiliateColour, "none", 1.4, 1.0, "5 3"});
    if (out && out->executed_stroke_onset_s) {
      const double te = *out->executed_stroke_onset_s;
      svg.line(x(te), y - 4, x(te), y + row_h + 4, {kOnsetColour, "none", 2.0});
      char b[64];
      std::snprintf(b, sizeof b, "%+.0f ms", 1000.0 * *out->errorS());
      svg.text(x(te) + 3, y - 3, b, 9, SvgDocument::Anchor::kStart, kOnsetColour);
    } else if (out && !out->arms.empty()) {
      svg.text(x(ph.stroke_start_s) + 3, y - 3, "stroke onset MISSED", 9,
               SvgDocument::Anchor::kStart, kActualColour);
    }
  }
  svg.save(path);
}

}  // namespace coverbal::perform
