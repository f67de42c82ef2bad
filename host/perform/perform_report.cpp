#include "host/perform/perform_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>

#include "shared/util/json.hpp"

namespace coverbal::perform {

namespace {

constexpr const char* kOnsetDefinition =
    "executed stroke onset: the first time after the gesture's preparation starts that the actual "
    "wrist (FK of the plant's joints) comes within 10 mm of the planned stroke-start position; "
    "not by planned onset + 500 ms: missed (an error)";

constexpr const char* kLagDefinition =
    "path lag: the shift that best aligns the actual wrist velocity with the plan's over the "
    "preparation, independent of static position error";

constexpr const char* kStrokeDefinition =
    "stroke: its end is reached when the actual wrist comes within 10 mm of the planned "
    "stroke-end position as often as the plan does over its stroke (never: missed); the executed "
    "stroke end is the planned one plus the velocity-alignment lag over the stroke's last 300 ms "
    "and 150 ms after; RMS and max of the wrist error over the planned stroke phase; the path lag "
    "over it. Goals: RMS <= 15 mm, end within +-30 ms";

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

std::string ms(double s) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", s * 1000.0);
  return b;
}

std::string jnum(double v) {
  if (!std::isfinite(v)) return "null";
  char b[40];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

// NaN for none.
double medianOf(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

std::string jms(double s) {
  if (!std::isfinite(s)) return "null";
  char b[40];
  std::snprintf(b, sizeof b, "%.3f", s * 1000.0);
  return b;
}

const char* sideName(int s) {
  return s == 0 ? "left" : "right";
}

}  // namespace

bool strokeOnsetsWithinBound(const PerformResult& r, double bound_s) {
  for (const auto& g : r.gestures) {
    if (g.arms.empty()) continue;
    const auto e = g.errorS();
    if (!e || std::abs(*e) > bound_s) return false;
  }
  return true;
}

std::string summaryText(const PerformResult& r) {
  std::ostringstream o;
  char b[512];
  std::snprintf(b, sizeof b, "performed %s (%s, %s) on %s\n", r.murml_path.c_str(),
                r.condition.c_str(), r.forward_model ? "forward model" : "no forward model",
                r.robot.c_str());
  o << b;
  if (r.utterance_text.empty())
    // A gesture-only utterance: what waited is the motion's timeline, not speech.
    std::snprintf(b, sizeof b,
                  "  no speech (gesture-only utterance: timed by <timing> or as soon as "
                  "prepared; its timeline starts %.3f s late for the first preparation)",
                  r.pause_s);
  else
    std::snprintf(b, sizeof b,
                  "  speech %.3f s by %s (%.3f s of inserted pauses: %.3f s before the first "
                  "word, longest after it %.3f s)",
                  r.audio_s, r.voice.c_str(), r.pause_s, r.pause_before_first_word_s,
                  r.max_pause_after_first_word_s);
  o << b;
  std::snprintf(b, sizeof b, ", %zu chunks, %zu frames, simulated %.3f s\n  controller: %s\n",
                r.chunks, r.frames, r.sim_s, r.controller.c_str());
  o << b;
  if (r.gestures.empty())
    o << "  no gestures (speech only)\n";
  else {
    o << "  gesture              arms         onset goal   planned  executed    error  (ms, plan "
         "time)\n";
    for (const auto& g : r.gestures) {
      std::snprintf(
          b, sizeof b, "  %-20s %-12s %10s %9s %9s %8s", g.id.c_str(), g.effectors.c_str(),
          ms(g.affiliate_onset_s).c_str(), ms(g.planned_stroke_onset_s).c_str(),
          g.executed_stroke_onset_s ? ms(*g.executed_stroke_onset_s).c_str() : "-",
          g.errorS() ? (std::string(*g.errorS() >= 0 ? "+" : "") + ms(*g.errorS())).c_str()
                     : (g.arms.empty() ? "n/a" : "MISSED"));
      o << b;
      if (g.onset_goal != "affiliate")
        o << (g.onset_goal == "timing" ? "  (<timing>)" : "  (untimed: as soon as prepared)");
      if (g.errorS())
        o << (std::abs(*g.errorS()) <= kStrokeOnsetBound_s ? "  ok (±20 ms)" : "  OUTSIDE ±20 ms");
      if (g.path_lag_s) {
        std::snprintf(b, sizeof b, "  path lag %+.0f ms", 1000.0 * *g.path_lag_s);
        o << b;
      }
      bool stroke_moves = false;
      for (const auto& a : g.arms) stroke_moves |= a.stroke.samples > 0;
      if (!g.arms.empty() && !stroke_moves) {
        o << "\n      stroke: none (a posture: its hand comes to rest in the stroke start)";
      } else if (!g.arms.empty()) {
        o << "\n      stroke: end ";
        if (g.stroke_end_error_s) {
          std::snprintf(b, sizeof b, "%s (%+.0f ms)", ms(*g.executed_stroke_end_s).c_str(),
                        1000.0 * *g.stroke_end_error_s);
          o << b;
        } else {
          o << (g.stroke_end_missed ? "MISSED" : "n/a (shorter than the radius)");
        }
        std::snprintf(b, sizeof b, ", wrist RMS %.1f mm, max %.1f mm", 1000.0 * g.stroke_rms_m,
                      1000.0 * g.stroke_max_m);
        o << b;
        if (g.stroke_path_lag_s) {
          std::snprintf(b, sizeof b, ", path lag %+.0f ms", 1000.0 * *g.stroke_path_lag_s);
          o << b;
        }
        o << (g.strokeFaithful() ? "  ok" : "  OUTSIDE the stroke goals");
      }
      if (!g.note.empty()) o << "\n      " << g.note;
      for (const auto& h : g.head_keys) {
        std::snprintf(b, sizeof b, "\n      head: %s turns at key %d: planned %+.1f deg at %s ms",
                      h.joint.c_str(), h.key, h.planned_rad * kRadToDeg, ms(h.planned_t_s).c_str());
        o << b;
        if (h.executed_t_s) {
          std::snprintf(b, sizeof b, ", executed %+.1f deg at %s ms (%+.0f ms)",
                        h.executed_rad * kRadToDeg, ms(*h.executed_t_s).c_str(),
                        1000.0 * *h.lagS());
          o << b;
        } else {
          o << ", not measured";
        }
      }
      o << "\n";
    }
    o << "  (" << kOnsetDefinition << "; " << kLagDefinition << "; " << kStrokeDefinition << ")\n";
  }
  for (const auto& t : r.tracking) {
    std::snprintf(b, sizeof b,
                  "  %s wrist tracking error vs plan: RMS %.1f mm, max %.1f mm at %.3f s (%zu "
                  "ticks)\n",
                  sideName(t.side), t.rms_m * 1000.0, t.max_m * 1000.0, t.max_at_s, t.samples);
    o << b;
  }
  std::snprintf(b, sizeof b,
                "  limits: %lld ticks limited in %zu stretches%s%s; end-stop clamps %lld; max "
                "joint-limit excess %.3g rad\n",
                static_cast<long long>(r.limited_ticks), r.limit_episodes,
                r.worst_limit.empty() ? "" : ", worst: ", r.worst_limit.c_str(),
                static_cast<long long>(r.end_stop_clamps), r.max_joint_limit_excess_rad);
  o << b;
  o << "  supervisor:";
  for (std::size_t i = 0; i < r.supervisor_events.size(); ++i)
    o << (i ? "; " : " ") << r.supervisor_events[i];
  o << "\n";
  if (!r.controller_counters.empty()) {
    o << "  controller counters:";
    for (const auto& c : r.controller_counters) o << " " << c;
    o << "\n";
  }
  for (const auto& a : r.adaptations) o << "  adaptation: " << a << "\n";
  for (const auto& pt : r.bml_feedback) {
    std::snprintf(b, sizeof b, "  bml %-36s planned %8.3f s, ", pt.id.c_str(), pt.planned_s);
    o << b;
    if (pt.reached_s) {
      std::snprintf(b, sizeof b, "reached %.3f s%s\n", *pt.reached_s,
                    pt.measured ? " (measured)" : "");
      o << b;
    } else {
      o << "NOT REACHED\n";
    }
  }
  o << "  files: " << r.out_dir << "/ {";
  bool first = true;
  for (const auto& [role, path] : r.files) {
    const auto slash = path.find_last_of('/');
    o << (first ? "" : ", ") << (slash == std::string::npos ? path : path.substr(slash + 1));
    first = false;
  }
  o << "}\n";
  return o.str();
}

std::string summaryJson(const PerformResult& r) {
  std::ostringstream o;
  std::size_t faithful = 0;
  for (const auto& g : r.gestures) faithful += !g.arms.empty() && g.strokeFaithful();
  o << "{\n  \"murml\": " << json::quote(r.murml_path) << ",\n  \"robot\": " << json::quote(r.robot)
    << ",\n  \"condition\": " << json::quote(r.condition)
    << ",\n  \"forward_model\": " << (r.forward_model ? "true" : "false")
    << ",\n  \"controller\": " << json::quote(r.controller)
    << ",\n  \"text\": " << json::quote(r.utterance_text)
    << ",\n  \"voice\": " << json::quote(r.voice) << ",\n  \"audio_s\": " << jnum(r.audio_s)
    << ",\n  \"inserted_pause_s\": " << jnum(r.pause_s)
    << ",\n  \"pause_before_first_word_s\": " << jnum(r.pause_before_first_word_s)
    << ",\n  \"max_pause_after_first_word_s\": " << jnum(r.max_pause_after_first_word_s)
    << ",\n  \"plan_end_s\": " << jnum(r.plan_end_s) << ",\n  \"simulated_s\": " << jnum(r.sim_s)
    << ",\n  \"epoch_s\": " << jnum(r.epoch_s)
    << ",\n  \"command_lead_ms\": " << jms(r.command_lead_s)
    << ",\n  \"frame_lead_ms\": " << jms(r.frame_lead_s)
    << ",\n  \"runtime\": {\"on\": " << (r.runtime ? "true" : "false")
    << ", \"feedback\": " << (r.feedback ? "true" : "false")
    << ", \"corrections\": " << r.runtime_corrections
    << ", \"replanned_moves\": " << r.runtime_replanned_moves << ", \"arm_lead_ms\": ["
    << jms(r.arm_lead_s[0]) << ", " << jms(r.arm_lead_s[1]) << "]"
    << ", \"checks\": " << r.lateness_s.size()
    << ", \"median_lateness_ms\": " << jms(medianOf(r.lateness_s)) << "}"
    << ",\n  \"frames\": " << r.frames << ",\n  \"chunks\": " << r.chunks
    << ",\n  \"trace_rows\": " << r.trace_rows
    << ",\n  \"stroke_onset_definition\": " << json::quote(kOnsetDefinition)
    << ",\n  \"path_lag_definition\": " << json::quote(kLagDefinition)
    << ",\n  \"stroke_onset_bound_ms\": " << jms(kStrokeOnsetBound_s)
    << ",\n  \"all_within_bound\": " << (strokeOnsetsWithinBound(r) ? "true" : "false")
    << ",\n  \"stroke_definition\": " << json::quote(kStrokeDefinition)
    << ",\n  \"strokes_faithful\": " << faithful << ",\n  \"gestures\": [";
  for (std::size_t i = 0; i < r.gestures.size(); ++i) {
    const auto& g = r.gestures[i];
    const double nan = std::nan("");
    o << (i ? "," : "") << "\n    {\"id\": " << json::quote(g.id)
      << ", \"effectors\": " << json::quote(g.effectors)
      << ", \"onset_goal\": " << json::quote(g.onset_goal)
      << ", \"affiliate_onset_ms\": " << jms(g.affiliate_onset_s)
      << ", \"planned_stroke_onset_ms\": " << jms(g.planned_stroke_onset_s)
      << ", \"executed_stroke_onset_ms\": " << jms(g.executed_stroke_onset_s.value_or(nan))
      << ", \"stroke_onset_error_ms\": " << jms(g.errorS().value_or(nan))
      << ", \"path_lag_ms\": " << jms(g.path_lag_s.value_or(nan))
      << ", \"missed\": " << (!g.arms.empty() && !g.executed_stroke_onset_s ? "true" : "false")
      << ",\n     \"preparation_start_ms\": " << jms(g.preparation_start_s)
      << ", \"stroke_end_ms\": " << jms(g.stroke_end_s)
      << ", \"hold_end_ms\": " << jms(g.hold_end_s)
      << ", \"retraction_end_ms\": " << jms(g.retraction_end_s)
      << ", \"retracts\": " << (g.retracts ? "true" : "false")
      << ", \"arrives_at_rest\": " << (g.arrives_at_rest ? "true" : "false")
      << ",\n     \"executed_stroke_end_ms\": " << jms(g.executed_stroke_end_s.value_or(nan))
      << ", \"stroke_end_error_ms\": " << jms(g.stroke_end_error_s.value_or(nan))
      << ", \"stroke_end_missed\": " << (g.stroke_end_missed ? "true" : "false")
      << ", \"stroke_rms_mm\": " << jnum(g.stroke_rms_m * 1000.0)
      << ", \"stroke_max_mm\": " << jnum(g.stroke_max_m * 1000.0)
      << ", \"stroke_path_lag_ms\": " << jms(g.stroke_path_lag_s.value_or(nan))
      << ", \"stroke_faithful\": " << (g.strokeFaithful() ? "true" : "false")
      << ",\n     \"note\": " << json::quote(g.note) << ",\n     \"head_keys\": [";
    for (std::size_t k = 0; k < g.head_keys.size(); ++k) {
      const auto& h = g.head_keys[k];
      o << (k ? ", " : "") << "{\"key\": " << h.key << ", \"joint\": " << json::quote(h.joint)
        << ", \"planned_ms\": " << jms(h.planned_t_s)
        << ", \"planned_deg\": " << jnum(h.planned_rad * kRadToDeg)
        << ", \"executed_ms\": " << jms(h.executed_t_s.value_or(nan))
        << ", \"executed_deg\": " << jnum(h.executed_t_s ? h.executed_rad * kRadToDeg : nan)
        << ", \"lag_ms\": " << jms(h.lagS().value_or(nan)) << "}";
    }
    o << "],\n     \"arms\": [";
    for (std::size_t k = 0; k < g.arms.size(); ++k) {
      const auto& a = g.arms[k];
      o << (k ? ", " : "") << "{\"side\": \"" << sideName(a.side) << "\", \"stroke_start_W_m\": ["
        << jnum(a.p_star_W.x()) << ", " << jnum(a.p_star_W.y()) << ", " << jnum(a.p_star_W.z())
        << "], \"executed_stroke_onset_ms\": " << jms(a.measured.onset_s.value_or(nan))
        << ", \"path_lag_ms\": " << jms(a.path_lag_s.value_or(nan))
        << ", \"closest_mm\": " << jnum(a.measured.closest_m * 1000.0)
        << ", \"closest_at_ms\": " << jms(a.measured.closest_at_s) << ",\n       \"stroke\": {"
        << "\"planned_start_ms\": " << jms(a.stroke.planned_start_s)
        << ", \"planned_end_ms\": " << jms(a.stroke.planned_end_s)
        << ", \"end_entries\": " << a.stroke.planned_entries
        << ", \"planned_end_entry_ms\": " << jms(a.stroke.planned_end_entry_s.value_or(nan))
        << ", \"end_reached_ms\": " << jms(a.stroke.end_reached_s.value_or(nan))
        << ", \"end_lag_ms\": " << jms(a.stroke.end_lag_s.value_or(nan))
        << ", \"executed_end_ms\": " << jms(a.stroke.executed_end_s.value_or(nan))
        << ", \"end_error_ms\": " << jms(a.stroke.endErrorS().value_or(nan))
        << ", \"end_closest_mm\": " << jnum(a.stroke.end_closest_m * 1000.0)
        << ", \"samples\": " << a.stroke.samples
        << ", \"rms_mm\": " << jnum(a.stroke.rms_m * 1000.0)
        << ", \"max_mm\": " << jnum(a.stroke.max_m * 1000.0)
        << ", \"max_at_ms\": " << jms(a.stroke.max_at_s)
        << ", \"path_lag_ms\": " << jms(a.stroke.path_lag_s.value_or(nan)) << "}}";
    }
    o << "]}";
  }
  o << "\n  ],\n  \"bml_feedback\": [";
  for (std::size_t i = 0; i < r.bml_feedback.size(); ++i)
    o << (i ? "," : "") << "\n    " << toJsonLine(r.bml_feedback[i]);
  o << (r.bml_feedback.empty() ? "" : "\n  ") << "],\n  \"tracking\": [";
  for (std::size_t i = 0; i < r.tracking.size(); ++i) {
    const auto& t = r.tracking[i];
    o << (i ? ", " : "") << "\n    {\"side\": \"" << sideName(t.side)
      << "\", \"samples\": " << t.samples << ", \"rms_mm\": " << jnum(t.rms_m * 1000.0)
      << ", \"max_mm\": " << jnum(t.max_m * 1000.0) << ", \"max_at_ms\": " << jms(t.max_at_s)
      << "}";
  }
  o << "\n  ],\n  \"limits\": {\"limited_ticks\": " << r.limited_ticks
    << ", \"stretches\": " << r.limit_episodes << ", \"worst\": " << json::quote(r.worst_limit)
    << ", \"end_stop_clamps\": " << r.end_stop_clamps
    << ", \"max_joint_limit_excess_rad\": " << jnum(r.max_joint_limit_excess_rad)
    << "},\n  \"supervisor_events\": [";
  for (std::size_t i = 0; i < r.supervisor_events.size(); ++i)
    o << (i ? ", " : "") << json::quote(r.supervisor_events[i]);
  o << "],\n  \"controller_counters\": [";
  for (std::size_t i = 0; i < r.controller_counters.size(); ++i)
    o << (i ? ", " : "") << json::quote(r.controller_counters[i]);
  o << "],\n  \"last_drive_return\": " << r.last_drive_return << ",\n  \"adaptations\": [";
  for (std::size_t i = 0; i < r.adaptations.size(); ++i)
    o << (i ? ", " : "") << json::quote(r.adaptations[i]);
  o << "],\n  \"warnings\": [";
  for (std::size_t i = 0; i < r.warnings.size(); ++i)
    o << (i ? ", " : "") << "\n    " << json::quote(r.warnings[i]);
  o << "],\n  \"plot_points_per_series\": " << r.plot_points_per_series
    << ",\n  \"out_dir\": " << json::quote(r.out_dir) << ",\n  \"files\": {";
  bool first = true;
  for (const auto& [role, path] : r.files) {
    o << (first ? "" : ", ") << json::quote(role) << ": " << json::quote(path);
    first = false;
  }
  o << "}\n}\n";
  return o.str();
}

}  // namespace coverbal::perform
