#include "host/scheduler/gesture_form.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "host/motor/time_law.hpp"
#include "host/scheduler/chunk_timing.hpp"
#include "shared/model/kinematics.hpp"

namespace coverbal::scheduler {

namespace {

using murml::Constraint;
using murml::ConstraintType;
using murml::Slot;

enum class Target { kLeft, kRight, kHead };

std::optional<Target> scopeTarget(const std::string& scope) {
  if (scope == "right_arm" || scope == "right" || scope == "righthand" || scope == "right_hand")
    return Target::kRight;
  if (scope == "left_arm" || scope == "left" || scope == "lefthand" || scope == "left_hand")
    return Target::kLeft;
  if (scope == "head" || scope == "neck" || scope == "eyes" || scope == "gaze")
    return Target::kHead;
  return std::nullopt;
}

std::string at(const murml::SourceLocation& w) {
  return w.file + ":" + std::to_string(w.line) + ":" + std::to_string(w.column);
}

struct ArmForm {
  bool used = false;
  std::optional<Eigen::Vector3d> p_start;
  std::optional<frames::HandShape> hand;
  std::optional<Eigen::Vector3d> finger_W;
  std::optional<Eigen::Vector3d> point_target_W;
  std::optional<murml::PalmOrientation> palm;
  std::vector<motor::MovementSegment> segments;
  Eigen::Vector3d cursor = Eigen::Vector3d::Zero();  // end of the last segment
  bool cursor_set = false;
  std::optional<Eigen::Vector3d> finger_end_W;
  std::optional<murml::PalmOrientation> palm_end;
  std::optional<frames::HandShape> hand_end;
};

class Mapper {
 public:
  Mapper(const murml::Gesture& g, const murml::TaskSpace& ts, const model::RobotModel& robot,
         const motor::VirtualHuman& skeleton)
      : g_(g), ts_(ts), robot_(robot), skeleton_(skeleton) {}

  GestureForm run() {
    const Target top = scopeTarget(g_.scope).value_or(Target::kRight);
    for (const Constraint& c : g_.constraints) walk(c, top, false);
    return finish();
  }

 private:
  void warn(const murml::SourceLocation& w, const std::string& what) {
    out_.warnings.push_back(at(w) + ": warning: gesture '" + g_.id + "': " + what);
  }
  [[noreturn]] void fail(const murml::SourceLocation& w, const std::string& what) const {
    throw std::runtime_error(at(w) + ": error: gesture '" + g_.id + "': " + what);
  }

  model::Side side(Target t) const {
    return t == Target::kLeft ? model::Side::kLeft : model::Side::kRight;
  }
  ArmForm& arm(Target t) { return arms_[model::index(side(t))]; }

  template <class T>
  const T* as(const murml::Value& v, const char* expected) const {
    if (std::holds_alternative<murml::Placeholder>(v.data))
      fail(v.where, "placeholder '$" + std::get<murml::Placeholder>(v.data).name +
                        "' is not bound; bind it before planning (e.g. --bind " +
                        std::get<murml::Placeholder>(v.data).name + "=…)");
    const T* p = std::get_if<T>(&v.data);
    if (!p) fail(v.where, std::string("expected ") + expected + ", found '" + v.text + "'");
    return p;
  }

  Eigen::Vector3d handPoint(const murml::Location& l, Target t, const murml::SourceLocation& w) {
    const murml::LocationPoint lp = ts_.handPoint_W(l, side(t));
    if (lp.clamped)
      warn(w, "location beyond the robot's reach (" + std::to_string(lp.requested_m) +
                  " m from the shoulder); pulled in");
    return lp.p_W;
  }

  void walk(const Constraint& c, Target inherited, bool in_sequence) {
    const Target t = scopeTarget(c.scope).value_or(inherited);
    switch (c.type) {
      case ConstraintType::kParallel:
        for (const Constraint& k : c.children) walk(k, t, false);
        return;
      case ConstraintType::kSequence:
        for (const Constraint& k : c.children) walk(k, t, true);
        return;
      case ConstraintType::kSymmetrical: {
        const Target dominant =
            scopeTarget(c.dominant).value_or(t == Target::kHead ? Target::kRight : t);
        motor::Symmetry s;
        s.mirror_sagittal = c.symmetry.mirror_sagittal;
        s.mirror_transversal = c.symmetry.mirror_transversal;
        s.mirror_frontal = c.symmetry.mirror_frontal;
        if (!s.mirror_sagittal && !s.mirror_transversal && !s.mirror_frontal)
          s.mirror_sagittal = true;
        // The centre is written in cm of the body frame, relative to the mid-shoulder point.
        s.centre_W = ts_.origin_W();
        if (c.center_B_cm) s.centre_W += *c.center_B_cm * ts_.metresPerCm();
        // Mirroring left-right is about the body's mid-plane whatever the centre's y says.
        symmetry_ = s;
        dominant_ = dominant;
        for (const Constraint& k : c.children) walk(k, dominant, false);
        return;
      }
      case ConstraintType::kStatic:
        onStatic(c, t, in_sequence);
        return;
      case ConstraintType::kDynamic:
        onDynamic(c, t);
        return;
    }
  }

  void onStatic(const Constraint& c, Target t, bool in_sequence) {
    if (!c.slot || !c.value) return;
    const murml::Value& v = *c.value;
    if (*c.slot == Slot::kGazeDirection || t == Target::kHead) {
      onGaze(c);
      return;
    }
    if (*c.slot == Slot::kNeck) {
      warn(c.where, "Neck constraints are not realised (the robot's head follows the gaze)");
      return;
    }
    ArmForm& a = arm(t);
    a.used = true;
    switch (*c.slot) {
      case Slot::kHandShape: {
        const frames::HandShape h = murml::robotHandShape(*as<murml::HandShape>(v, "a hand shape"));
        if (in_sequence && a.hand)
          a.hand_end = h;
        else
          a.hand = h;
        return;
      }
      case Slot::kHandLocation: {
        const Eigen::Vector3d p = handPoint(*as<murml::Location>(v, "a location"), t, v.where);
        if (!a.p_start) {
          a.p_start = p;
          a.cursor = p;
          a.cursor_set = true;
        } else if (in_sequence || !a.segments.empty()) {
          motor::MovementSegment s;
          s.kind = motor::MovementSegment::Kind::kLinear;
          s.p_W_end = p;
          a.segments.push_back(s);
          a.cursor = p;
        } else {
          warn(v.where, "a second HandLocation in parallel is ignored");
        }
        return;
      }
      case Slot::kExtFingerOrientation: {
        if (c.point_to) {
          const auto* l = std::get_if<murml::Location>(&v.data);
          Eigen::Vector3d target;
          if (l) {
            target = ts_.point_W(*l);
          } else {
            target = ts_.origin_W() + as<murml::Direction>(v, "a location to point at")->unit_B;
          }
          a.point_target_W = target;
          out_.deictic = true;
          out_.point_target_W = target;
          return;
        }
        const Eigen::Vector3d d = as<murml::Direction>(v, "a direction")->unit_B;
        if (in_sequence && a.finger_W)
          a.finger_end_W = d;
        else
          a.finger_W = d;
        return;
      }
      case Slot::kPalmOrientation: {
        const auto& p = *as<murml::PalmOrientation>(v, "a palm orientation");
        if (in_sequence && a.palm)
          a.palm_end = p;
        else
          a.palm = p;
        return;
      }
      default:
        return;
    }
  }

  void onGaze(const Constraint& c) {
    const murml::Value& v = *c.value;
    Eigen::Vector3d p;
    if (const auto* l = std::get_if<murml::Location>(&v.data)) {
      p = ts_.point_W(*l);
    } else if (const auto* d = std::get_if<murml::Direction>(&v.data)) {
      p = headPoint() + d->unit_B;
    } else {
      as<murml::Location>(v, "a gaze location or direction");
      return;
    }
    gaze_ = p;
  }

  Eigen::Vector3d headPoint() const {
    model::HeadData hd;
    model::forwardKinematics(robot_.head(), model::HeadJoints::Zero(), hd);
    return hd.X_WT.translation();
  }

  void onDynamic(const Constraint& c, Target t) {
    if (c.keyframing) {
      onKeyframes(*c.keyframing, c.where, t);
      return;
    }
    if (!c.slot) return;
    if (*c.slot != Slot::kHandLocation) {
      // Orientation and hand shape changes: the value at the end of the movement.
      for (const auto& e : c.elements) {
        if (e.values.empty()) continue;
        const murml::Value& last = e.values.back().value;
        ArmForm& a = arm(t);
        a.used = true;
        if (*c.slot == Slot::kPalmOrientation) {
          if (const auto* p = std::get_if<murml::PalmOrientation>(&last.data)) a.palm_end = *p;
        } else if (*c.slot == Slot::kExtFingerOrientation) {
          if (const auto* d = std::get_if<murml::Direction>(&last.data)) a.finger_end_W = d->unit_B;
        } else if (*c.slot == Slot::kHandShape) {
          if (const auto* h = std::get_if<murml::HandShape>(&last.data))
            a.hand_end = murml::robotHandShape(*h);
        } else if (*c.slot == Slot::kGazeDirection) {
          murml::Constraint gaze;
          gaze.type = murml::ConstraintType::kStatic;
          gaze.where = c.where;
          gaze.slot = Slot::kGazeDirection;
          gaze.value = last;
          onGaze(gaze);
        }
      }
      return;
    }
    ArmForm& a = arm(t);
    a.used = true;
    for (const auto& e : c.elements) {
      motor::MovementSegment s;
      const murml::Value* start = e.find("start");
      const murml::Value* end = e.find("end");
      using K = motor::MovementSegment::Kind;
      if (e.type == murml::DynamicElementType::kChop) {
        s.kind = K::kChop;
        if (start) s.chop_start_dir_W = as<murml::Direction>(*start, "a direction")->unit_B;
        if (end) s.chop_end_dir_W = as<murml::Direction>(*end, "a direction")->unit_B;
        ensureStart(a, t);
        a.segments.push_back(s);
        continue;
      }
      if (start) {
        const Eigen::Vector3d p0 =
            handPoint(*as<murml::Location>(*start, "a location"), t, start->where);
        if (!a.p_start) {
          a.p_start = p0;
          a.cursor = p0;
          a.cursor_set = true;
        } else if ((p0 - a.cursor).norm() > 0.01) {
          motor::MovementSegment join;
          join.kind = K::kLinear;
          join.p_W_end = p0;
          a.segments.push_back(join);
          a.cursor = p0;
        }
      }
      ensureStart(a, t);
      if (end) {
        s.p_W_end = handPoint(*as<murml::Location>(*end, "a location"), t, end->where);
      }
      switch (e.type) {
        case murml::DynamicElementType::kLinear:
          s.kind = K::kLinear;
          if (!end) {
            const murml::Value* dir = e.find("direction");
            const murml::Value* dist = e.find("distance");
            if (!dir || !dist)
              fail(e.where, "a linear movement needs an end, or a direction and a distance");
            s.direction_W = as<murml::Direction>(*dir, "a direction")->unit_B;
            s.distance_m = ts_.distance_m(*as<murml::Distance>(*dist, "a distance"));
          }
          break;
        case murml::DynamicElementType::kCurve: {
          s.kind = K::kCurve;
          if (!end) fail(e.where, "a curve needs an end location");
          if (const auto* n = e.find("normal"))
            s.normal_W = as<murml::Direction>(*n, "a direction")->unit_B;
          if (const auto* sh = e.find("shape")) {
            switch (*as<murml::CurveShape>(*sh, "a curve shape")) {
              case murml::CurveShape::kLeftC:
                s.shape = motor::CurveShape::kLeftC;
                break;
              case murml::CurveShape::kRightC:
                s.shape = motor::CurveShape::kRightC;
                break;
              case murml::CurveShape::kLeftS:
                s.shape = motor::CurveShape::kLeftS;
                break;
              case murml::CurveShape::kRightS:
                s.shape = motor::CurveShape::kRightS;
                break;
            }
          }
          if (const auto* x = e.find("extent"))
            s.extent = as<murml::NamedNumber>(*x, "an extent")->value;
          if (const auto* x = e.find("roundness"))
            s.roundness = as<murml::NamedNumber>(*x, "a roundness")->value;
          if (const auto* x = e.find("skewedness"))
            s.skewedness = as<murml::NamedNumber>(*x, "a skewedness")->value;
          break;
        }
        case murml::DynamicElementType::kVia:
          s.kind = K::kVia;
          for (const auto& dv : e.values)
            if (dv.type == "via")
              s.via_W.push_back(
                  handPoint(*as<murml::Location>(dv.value, "a location"), t, dv.value.where));
          if (!end) {
            if (s.via_W.empty()) fail(e.where, "a via movement needs via points or an end");
            s.p_W_end = s.via_W.back();
            s.via_W.pop_back();
          }
          break;
        case murml::DynamicElementType::kChop:
          break;
      }
      a.segments.push_back(s);
      a.cursor = s.p_W_end ? *s.p_W_end : a.cursor + s.direction_W * s.distance_m;
    }
  }

  void ensureStart(ArmForm& a, Target t) {
    if (a.p_start) return;
    murml::Location l;  // LocChest LocCCenter LocNorm
    a.p_start = ts_.handPoint_W(l, side(t)).p_W;
    a.cursor = *a.p_start;
    a.cursor_set = true;
  }

  void onKeyframes(const murml::Keyframing& k, const murml::SourceLocation& w, Target t) {
    // A keyframing scoped to the head or neck (by its own scope, or without one by the gesture's
    // or constraint's) plays only the neck's and skull's joints.
    const bool head_only =
        k.scope.empty() ? t == Target::kHead : scopeTarget(k.scope) == Target::kHead;
    motor::KeyframeAnimation anim;
    double t0 = 0.0;
    bool first = true;
    std::vector<std::string> dropped;
    for (const auto& phase : k.phases)
      for (const auto& f : phase.frames) {
        motor::Keyframe key;
        if (first) {
          t0 = f.ftime_s;
          first = false;
        }
        key.time_s = f.ftime_s - t0;
        for (const auto& j : f.posture.joints) {
          const int idx = skeleton_.jointIndex(j.joint);
          if (head_only && !skeleton_.isHeadJoint(idx)) {
            if ((idx >= 0 || !skeleton_.isIgnored(j.joint)) &&
                std::find(dropped.begin(), dropped.end(), j.joint) == dropped.end()) {
              dropped.push_back(j.joint);
              warn(f.where, "keyframing of scope '" + (k.scope.empty() ? g_.scope : k.scope) +
                                "' moves the neck and head only; joint '" + j.joint + "' ignored");
            }
            continue;
          }
          key.posture.push_back({j.joint, j.values_deg});
        }
        anim.frames.push_back(std::move(key));
      }
    if (anim.frames.empty()) {
      warn(w, "keyframing without frames is ignored");
      return;
    }
    for (const auto& key : anim.frames)
      for (const auto& j : key.posture) {
        const int idx = skeleton_.jointIndex(j.joint);
        if (skeleton_.isArmJoint(model::Side::kLeft, idx))
          out_.effectors |= kLeftArm;
        else if (skeleton_.isArmJoint(model::Side::kRight, idx))
          out_.effectors |= kRightArm;
        else if (skeleton_.isHeadJoint(idx))
          out_.effectors |= kHead;
      }
    // Neither an arm nor the head: the planner says so and ignores the keys.
    if ((out_.effectors & (kLeftArm | kRightArm | kHead)) == 0) out_.effectors |= kRightArm;
    keyframes_head_ = (out_.effectors & kHead) != 0;
    out_.keyframe_span_s = anim.frames.back().time_s;
    keyframes_ = std::move(anim);
  }

  GestureForm finish() {
    GestureForm& out = out_;
    out.spec.id = g_.id;
    for (int s = 0; s < 2; ++s) {
      ArmForm& a = arms_[s];
      if (!a.used) continue;
      const model::Side side = static_cast<model::Side>(s);
      if (symmetry_ && dominant_ && side != this->side(*dominant_)) continue;
      motor::ArmMovement m;
      m.side = side;
      m.hand_shape = a.hand.value_or(a.point_target_W ? frames::HandShape::kPointing
                                                      : frames::HandShape::kOpen);
      if (!a.p_start) {
        if (a.point_target_W) {
          // Point from a wrist placed on the shoulder→target ray, at 75 % of the reach.
          const Eigen::Vector3d& p_S = ts_.shoulder_W(side);
          Eigen::Vector3d d = *a.point_target_W - p_S;
          if (d.norm() < 1e-6) d = Eigen::Vector3d::UnitX();
          a.p_start = p_S + 0.75 * ts_.reach_m(side) * d.normalized();
        } else {
          ensureStart(a, s == 0 ? Target::kLeft : Target::kRight);
        }
      }
      m.p_WH_start = *a.p_start;
      Eigen::Vector3d finger = a.finger_W.value_or(Eigen::Vector3d::UnitX());
      if (a.point_target_W) {
        const Eigen::Vector3d d = *a.point_target_W - m.p_WH_start;
        if (d.norm() > 1e-6) finger = d.normalized();
        m.priority = motor::OrientationPriority::kFinger;
      }
      Eigen::Vector3d palm = a.palm ? ts_.palmNormal_W(*a.palm, finger) : Eigen::Vector3d(0, 0, -1);
      if (std::fabs(palm.normalized().dot(finger)) > 0.999) {
        palm = std::fabs(finger.z()) < 0.9 ? Eigen::Vector3d(0, 0, -1) : Eigen::Vector3d(-1, 0, 0);
        warn(g_.where,
             "palm orientation parallel to the extended fingers; palm turned perpendicular");
      }
      m.orientation.ext_finger_W = finger;
      m.orientation.palm_normal_W = palm;
      m.segments = a.segments;
      if ((a.finger_end_W || a.palm_end || a.hand_end) && !m.segments.empty()) {
        motor::HandOrientation end = m.orientation;
        if (a.finger_end_W) end.ext_finger_W = *a.finger_end_W;
        if (a.palm_end) end.palm_normal_W = ts_.palmNormal_W(*a.palm_end, end.ext_finger_W);
        if (std::fabs(end.palm_normal_W.normalized().dot(end.ext_finger_W.normalized())) < 0.999)
          m.segments.back().orientation_end = end;
        if (a.hand_end) m.segments.back().hand_shape = a.hand_end;
      } else if (a.hand_end && m.segments.empty()) {
        warn(g_.where, "a hand-shape change without movement is realised as the final shape");
        m.hand_shape = *a.hand_end;
      }
      // Stroke duration: ACE's amplitude law per segment on its straight-line amplitude.
      Eigen::Vector3d cursor = m.p_WH_start;
      for (const auto& seg : m.segments) {
        Eigen::Vector3d end = cursor;
        double amplitude = 0.0;
        if (seg.kind == motor::MovementSegment::Kind::kChop) {
          amplitude =
              0.25 * std::acos(std::clamp(
                         seg.chop_start_dir_W.normalized().dot(seg.chop_end_dir_W.normalized()),
                         -1.0, 1.0));
        } else {
          end = seg.p_W_end ? *seg.p_W_end : cursor + seg.direction_W * seg.distance_m;
          // Path amplitude: through the via points; a curve bulges by its extent.
          Eigen::Vector3d from = cursor;
          for (const auto& v : seg.via_W) {
            amplitude += (v - from).norm();
            from = v;
          }
          amplitude += (end - from).norm();
          if (seg.kind == motor::MovementSegment::Kind::kCurve) amplitude *= 1.0 + 0.5 * seg.extent;
        }
        out.stroke_duration_s +=
            std::isfinite(seg.duration_s) ? seg.duration_s : motor::amplitudeDuration(amplitude);
        cursor = end;
      }
      out.p_start_W[s] = m.p_WH_start;
      out.p_end_W[s] = cursor;
      out.effectors |= side == model::Side::kLeft ? kLeftArm : kRightArm;
      out.spec.arms.push_back(std::move(m));
    }
    if (symmetry_ && !out.spec.arms.empty()) {
      out.spec.symmetry = *symmetry_;
      out.effectors |= kLeftArm | kRightArm;
      // The mirrored arm's start/end for the forward model.
      const int dom = model::index(out.spec.arms.front().side);
      const int other = 1 - dom;
      auto mirror = [&](const Eigen::Vector3d& p) {
        Eigen::Vector3d q = p - symmetry_->centre_W;
        if (symmetry_->mirror_sagittal) q.y() = -q.y();
        if (symmetry_->mirror_transversal) q.z() = -q.z();
        if (symmetry_->mirror_frontal) q.x() = -q.x();
        return Eigen::Vector3d(q + symmetry_->centre_W);
      };
      if (out.p_start_W[dom]) out.p_start_W[other] = mirror(*out.p_start_W[dom]);
      if (out.p_end_W[dom]) out.p_end_W[other] = mirror(*out.p_end_W[dom]);
    }
    if (keyframes_) {
      out.spec.keyframes = *keyframes_;
      out.stroke_duration_s = std::max(out.stroke_duration_s, out.keyframe_span_s);
    }
    if (keyframes_head_) {
      // The head plays its keys; a gaze would fight them for it.
      if (gaze_)
        warn(g_.where, "the head's keyframes replace the gaze constraint (one head, two goals)");
    } else if (gaze_) {
      out.spec.gaze = motor::GazeTarget{*gaze_};
      out.effectors |= kHead;
    } else if (out.point_target_W) {
      // The head looks at a deictic gesture's target during its stroke.
      out.spec.gaze = motor::GazeTarget{*out.point_target_W};
      out.effectors |= kHead;
    }
    if (out.spec.arms.empty() && !out.spec.keyframes && !out.spec.gaze)
      warn(g_.where, "no constraint the robot can realise; the gesture is skipped");
    return out;
  }

  const murml::Gesture& g_;
  const murml::TaskSpace& ts_;
  const model::RobotModel& robot_;
  std::array<ArmForm, 2> arms_;
  std::optional<motor::Symmetry> symmetry_;
  std::optional<Target> dominant_;
  const motor::VirtualHuman& skeleton_;
  std::optional<motor::KeyframeAnimation> keyframes_;
  bool keyframes_head_ = false;  // the keyframes name a neck or skull joint
  std::optional<Eigen::Vector3d> gaze_;
  GestureForm out_;
};

}  // namespace

GestureForm mapGesture(const murml::Gesture& g, const murml::TaskSpace& task_space,
                       const model::RobotModel& robot, const motor::VirtualHuman& skeleton) {
  return Mapper(g, task_space, robot, skeleton).run();
}

}  // namespace coverbal::scheduler
