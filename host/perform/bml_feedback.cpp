#include "host/perform/bml_feedback.hpp"

#include <algorithm>
#include <cstdio>

#include "host/perform/perform_engine.hpp"
#include "shared/util/json.hpp"

namespace coverbal::perform {

namespace {

bool isBlockPoint(const std::string& id) {
  const auto colon = id.find(':');
  return colon != std::string::npos && id.find(':', colon + 1) == std::string::npos;
}

}  // namespace

std::vector<BmlSyncPoint> plannedBmlSyncPoints(const std::string& block, const murml::Utterance& u,
                                               const scheduler::PlannedUtterance& p,
                                               double lead_s) {
  std::vector<BmlSyncPoint> out;
  // A point of the block (no behaviour), of a speech (`who` its id) or of a behaviour.
  auto add = [&](const std::string& who, const std::string& point, double t_s,
                 bool behaviour) -> BmlSyncPoint& {
    BmlSyncPoint pt;
    pt.id = block + ":" + (who.empty() ? "" : who + ":") + point;
    pt.planned_s = t_s;
    if (behaviour) {
      pt.behaviour = who;
      pt.point = point;
    }
    return out.emplace_back(std::move(pt));
  };
  add("", "start", 0.0, false);
  for (const murml::Speech& s : u.speech)
    for (const murml::TimeMarker& m : s.markers)
      if (const speech::Marker* sm = p.speech.findMarker(m.id))
        add(s.id, m.id, sm->time_ms / 1000.0, false);
  for (const scheduler::PlannedGesture& g : p.gestures) {
    const scheduler::GesturePhases& ph = g.phases;
    add(g.id, "start", ph.preparation_start_s, true);
    BmlSyncPoint& onset = add(g.id, "strokeStart", ph.stroke_start_s, true);
    onset.after_s = ph.preparation_start_s;
    // Where the motor program's stroke begins (the preparation's arrival after the onset).
    motor::PlanSample at;
    p.motion.evaluate(ph.stroke_start_s - g.command_lead_s + g.arrival_s, at);
    for (int s = 0; s < 2; ++s) {
      const unsigned bit = s == 0 ? scheduler::kLeftArm : scheduler::kRightArm;
      if (!(g.form.effectors & bit) || !at.arm[static_cast<std::size_t>(s)].active) continue;
      onset.arms |= bit;
      onset.p_start_W[static_cast<std::size_t>(s)] = at.arm[static_cast<std::size_t>(s)].p_WH;
    }
    add(g.id, "strokeEnd", ph.stroke_end_s + g.arrival_s, true);
    add(g.id, "end", std::max(ph.retraction_end_s, ph.hold_end_s), true);
  }
  add("", "end", std::max(p.end_s, lead_s), false);
  std::stable_sort(
      out.begin() + 1, out.end() - 1,
      [](const BmlSyncPoint& a, const BmlSyncPoint& b) { return a.planned_s < b.planned_s; });
  return out;
}

void reachBmlSyncPoints(const std::vector<GestureOutcome>& gestures,
                        std::vector<BmlSyncPoint>& points) {
  for (BmlSyncPoint& pt : points) {
    pt.reached_s = pt.planned_s;
    pt.measured = false;
    for (const GestureOutcome& g : gestures) {
      if (g.id != pt.behaviour) continue;
      if (pt.point == "strokeStart" && !g.arms.empty()) {
        pt.reached_s = g.executed_stroke_onset_s;  // empty: missed
        pt.measured = true;
      } else if (pt.point == "strokeEnd" && g.executed_stroke_end_s) {
        pt.reached_s = g.executed_stroke_end_s;
        pt.measured = true;
      }
    }
  }
}

std::vector<const BmlSyncPoint*> observeBmlSyncPoints(double t_s,
                                                      const std::array<Eigen::Vector3d, 2>& p_W,
                                                      double radius_m,
                                                      std::vector<BmlSyncPoint>& points) {
  std::vector<const BmlSyncPoint*> now;
  for (BmlSyncPoint& pt : points) {
    if (pt.reached_s) continue;
    bool reached = false;
    if (pt.arms != 0) {
      if (t_s < pt.after_s) continue;
      reached = true;
      for (int s = 0; s < 2; ++s)
        if (pt.arms & (s == 0 ? scheduler::kLeftArm : scheduler::kRightArm))
          reached = reached &&
                    (p_W[static_cast<std::size_t>(s)] - pt.p_start_W[static_cast<std::size_t>(s)])
                            .norm() <= radius_m;
      pt.measured = reached;
    } else {
      reached = t_s >= pt.planned_s;
    }
    if (!reached) continue;
    pt.reached_s = t_s;
    now.push_back(&pt);
  }
  return now;
}

std::string toJsonLine(const BmlSyncPoint& p) {
  char t[64];
  std::string line = std::string("{\"bml\": \"") +
                     (isBlockPoint(p.id) ? "blockProgress" : "syncPointProgress") +
                     "\", \"id\": " + json::quote(p.id);
  std::snprintf(t, sizeof t, ", \"planned_s\": %.4f", p.planned_s);
  line += t;
  if (p.reached_s) {
    std::snprintf(t, sizeof t, ", \"t_s\": %.4f", *p.reached_s);
    line += t;
  } else {
    line += ", \"t_s\": null";
  }
  line += std::string(", \"measured\": ") + (p.measured ? "true" : "false") + "}";
  return line;
}

}  // namespace coverbal::perform
