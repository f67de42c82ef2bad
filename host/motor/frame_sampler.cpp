#include "host/motor/frame_sampler.hpp"

#include <algorithm>
#include <array>
#include <map>
#include <cmath>
#include <limits>

#include "host/motor/motor_error.hpp"
#include "shared/frames/frame_interpolation.hpp"

namespace coverbal::motor {

namespace {

std::int64_t toNs(double t_s) {
  return std::llround(t_s * 1e9);
}

// Tolerances as the deviation check uses them: 1 / position tolerance, and 1 / the quaternion
// chord of the orientation tolerance. The chord |q_a − q_b| = 2 sin(θ/4) of a rotation by θ is
// monotonic in θ and equals θ/2 to 1e-5 relative at a few degrees, so the ratio needs no acos.
struct Tolerance {
  double inv_position = 0.0;
  double inv_chord = 0.0;
  double inv_angle = 0.0;
  explicit Tolerance(const SamplingOptions& o)
      : inv_position(1.0 / o.tolerance_position_m),
        inv_chord(1.0 / (2.0 * std::sin(0.25 * o.tolerance_orientation_rad))),
        inv_angle(1.0 / o.tolerance_orientation_rad) {}
};

// Running worst of one check: the smallest |q_a · q_b| seen (the angle is computed only when it
// grows).
struct Worst {
  Deviation dev;
  double min_abs_dot = 1.0;
};

// Adds the deviation of `interp` from `plan` at t; returns the largest tolerance ratio, or — where
// the gaze's cannot exceed max(floor, the arms') — the arms' (the caller keeps the largest ratio
// seen, floor, and compares with it: the same decisions and values as with the gaze's).
double accumulate(const frames::TaskFrame& interp, const frames::TaskFrame& plan, double t_s,
                  const Tolerance* tol, const Eigen::Vector3d& p_W_eye, Worst& w,
                  double floor = 0.0) {
  Deviation& d = w.dev;
  double ratio = 0.0;
  for (int i = 0; i < 2; ++i) {
    if (!plan.arm[i].active) continue;
    const double pe = (interp.arm[i].p_WH - plan.arm[i].p_WH).norm();
    const double adot = std::min(1.0, std::abs(interp.arm[i].R_WH.dot(plan.arm[i].R_WH)));
    if (pe > d.position_m) {
      d.position_m = pe;
      d.position_at_s = t_s;
    }
    if (adot < w.min_abs_dot) {
      w.min_abs_dot = adot;
      d.orientation_rad = 2.0 * std::acos(adot);
      d.orientation_at_s = t_s;
    }
    if (tol != nullptr) {
      const double chord = std::sqrt(std::max(0.0, 2.0 - 2.0 * adot));
      ratio = std::max({ratio, pe * tol->inv_position, chord * tol->inv_chord});
    }
  }
  if (plan.gaze_active) {
    d.gaze_m = std::max(d.gaze_m, (interp.p_WG - plan.p_WG).norm());
    const Eigen::Vector3d a = interp.p_WG - p_W_eye, b = plan.p_WG - p_W_eye;
    const double sin_part = a.cross(b).norm(), cos_part = a.dot(b);
    // atan2(s, c) ≤ s / c for c > 0 (kept above the computed angle's rounding by the factor): the
    // angle is computed only where it may raise the worst gaze angle or the worst ratio.
    const double bound = cos_part > 0.0 ? sin_part / cos_part * (1.0 + 1e-9)
                                        : std::numeric_limits<double>::infinity();
    if (!(bound <= d.gaze_rad &&
          (tol == nullptr || bound * tol->inv_angle <= std::max(ratio, floor)))) {
      const double ga = std::atan2(sin_part, cos_part);
      d.gaze_rad = std::max(d.gaze_rad, ga);
      if (tol != nullptr) ratio = std::max(ratio, ga * tol->inv_angle);
    }
  }
  return ratio;
}

struct Candidate {
  double t_s = 0.0;
  long grid = -1;  // index on the rate-r grid, -1: not a grid point
  bool boundary = false;
  bool hard = false;
  frames::TaskFrame frame;
};

struct IntervalResult {
  double ratio = 0.0;  // worst deviation / tolerance
  double worst_t_s = 0.0;
  Deviation dev;
};

// The sampler's buffers, kept from one call to the next on each thread: a plan of a few seconds
// fills about half a megabyte of frames, and a fresh block of that size is mmap'ed and
// page-faulted on every call (most of the sampler's time on a VM), where a kept one is reused.
struct Workspace {
  struct Slot {  // a candidate before its frame is evaluated (sorted and merged without it)
    double t_s;
    long grid;
    bool boundary, hard;
  };
  std::vector<Slot> all;
  std::vector<Candidate> cand;
  std::vector<std::int64_t> dense_ns;
  std::vector<frames::TaskFrame> dense;
};

Workspace& workspace() {
  thread_local Workspace w;
  return w;
}

class Core {
 public:
  Core(const MotorPlan& plan, const SamplingOptions& o)
      : plan_(plan),
        o_(o),
        tol_(o),
        ws_(workspace()),
        cand_(ws_.cand),
        dense_ns_(ws_.dense_ns),
        dense_(ws_.dense) {
    const double t0 = plan.startTime(), t1 = plan.endTime();
    // Candidates: the rate-r grid, segment/phase boundaries and switches, merged within 1 ms
    // (a switch wins over a boundary, a boundary over a grid point).
    const std::vector<double> boundaries = plan.segmentBoundaries();
    const std::vector<double> switches = plan.switchTimes();
    const long n_grid = static_cast<long>(std::floor((t1 - t0) * o.rate_hz + 1e-9));
    std::vector<Workspace::Slot>& all = ws_.all;
    all.clear();
    for (long k = 0; k <= n_grid; ++k)
      all.push_back({t0 + static_cast<double>(k) / o.rate_hz, k, false, false});
    for (double t : boundaries) all.push_back({t, -1, true, false});
    for (double t : switches) all.push_back({t, -1, true, true});
    std::stable_sort(
        all.begin(), all.end(),
        [](const Workspace::Slot& a, const Workspace::Slot& b) { return a.t_s < b.t_s; });
    cand_.clear();
    for (const Workspace::Slot& c : all) {
      if (c.t_s < t0 - 1e-12 || c.t_s > t1 + 1e-12) continue;
      if (!cand_.empty() && c.t_s - cand_.back().t_s < 1e-3) {
        Candidate& p = cand_.back();
        const int rank_c = c.hard ? 2 : (c.boundary ? 1 : 0);
        const int rank_p = p.hard ? 2 : (p.boundary ? 1 : 0);
        const long grid = p.grid >= 0 ? p.grid : c.grid;
        if (rank_c > rank_p) p.t_s = c.t_s;
        p.grid = grid;
        p.boundary = p.boundary || c.boundary;
        p.hard = p.hard || c.hard;
        continue;
      }
      Candidate n;
      n.t_s = c.t_s;
      n.grid = c.grid;
      n.boundary = c.boundary;
      n.hard = c.hard;
      cand_.push_back(n);
    }
    // The plan's end must be a frame even when it fell within 1 ms of a grid point.
    cand_.back().hard = true;
    cand_.front().hard = true;
    // Check grid.
    const double dt = 1.0 / o.check_rate_hz;
    dense_ns_.clear();
    dense_.clear();
    for (double t = t0; t < t1; t += dt) {
      dense_ns_.push_back(toNs(t));
      dense_.push_back(FrameSampler::frameAt(plan, dense_ns_.back()));
    }
    // Candidate frames; most grid points are check points too (the same plan time in ns: the
    // same frame).
    for (std::size_t i = 0; i < cand_.size(); ++i) {
      Candidate& c = cand_[i];
      const std::int64_t t_ns = toNs(c.t_s);
      const auto it = std::lower_bound(dense_ns_.begin(), dense_ns_.end(), t_ns);
      c.frame = it != dense_ns_.end() && *it == t_ns
                    ? dense_[static_cast<std::size_t>(it - dense_ns_.begin())]
                    : FrameSampler::frameAt(plan, t_ns);
      c.frame.sequence = static_cast<std::uint32_t>(i);
    }
  }

  const std::vector<Candidate>& candidates() const { return cand_; }

  // Deviation on (a, b) with neighbours p, n (indices into candidates, -1 = none).
  // With a finite `limit` the scan stops at the first point beyond it (r.ratio > limit then, and
  // the rest of r is partial).
  // stride > 1: every stride-th check point only (a lower bound of the window's deviation).
  IntervalResult evalWindow(long p, long a, long b, long n,
                            double limit = std::numeric_limits<double>::infinity(),
                            long stride = 1) const {
    IntervalResult r;
    const auto& A = cand_[static_cast<std::size_t>(a)].frame;
    const auto& B = cand_[static_cast<std::size_t>(b)].frame;
    const frames::TaskFrame* P = p >= 0 ? &cand_[static_cast<std::size_t>(p)].frame : nullptr;
    const frames::TaskFrame* N = n >= 0 ? &cand_[static_cast<std::size_t>(n)].frame : nullptr;
    auto lo = std::upper_bound(dense_ns_.begin(), dense_ns_.end(), A.plan_time_ns);
    auto hi = std::lower_bound(dense_ns_.begin(), dense_ns_.end(), B.plan_time_ns);
    const frames::FrameSpan span(P, A, B, N);
    frames::TaskFrame out;
    Worst w;
    for (auto it = lo; it < hi; it += std::min<long>(stride, hi - it)) {
      const std::size_t j = static_cast<std::size_t>(it - dense_ns_.begin());
      span.at(*it, out);
      const double t_s = static_cast<double>(*it) * 1e-9;
      const double ratio = accumulate(out, dense_[j], t_s, &tol_, plan_.gazeOrigin_W(), w, r.ratio);
      if (ratio > r.ratio) {
        r.ratio = ratio;
        r.worst_t_s = t_s;
        if (ratio > limit) break;
      }
    }
    r.dev = w.dev;
    return r;
  }

  // Worst deviation of a whole selection. Windows already scanned in full (strategy 3's cache)
  // are not scanned again.
  IntervalResult evalAll(const std::vector<long>& sel) const {
    IntervalResult total;
    for (std::size_t k = 0; k + 1 < sel.size(); ++k) {
      merge(total, cached(k > 0 ? sel[k - 1] : -1, sel[k], sel[k + 1],
                          k + 2 < sel.size() ? sel[k + 2] : -1));
    }
    return total;
  }

  static void merge(IntervalResult& total, const IntervalResult& r) {
    if (r.ratio > total.ratio) {
      total.ratio = r.ratio;
      total.worst_t_s = r.worst_t_s;
    }
    if (r.dev.position_m > total.dev.position_m) {
      total.dev.position_m = r.dev.position_m;
      total.dev.position_at_s = r.dev.position_at_s;
    }
    if (r.dev.orientation_rad > total.dev.orientation_rad) {
      total.dev.orientation_rad = r.dev.orientation_rad;
      total.dev.orientation_at_s = r.dev.orientation_at_s;
    }
    total.dev.gaze_m = std::max(total.dev.gaze_m, r.dev.gaze_m);
    total.dev.gaze_rad = std::max(total.dev.gaze_rad, r.dev.gaze_rad);
  }

  std::vector<long> adaptive() const {
    const double limit = o_.tolerance_margin;
    std::vector<long> sel = segmentEnds();
    // Refinement: wherever a window exceeds the limit, add the candidate nearest its worst point.
    // Windows whose four frames did not change come from the cache.
    for (;;) {
      std::vector<long> add;
      for (std::size_t k = 0; k + 1 < sel.size(); ++k) {
        if (sel[k + 1] - sel[k] < 2) continue;  // no candidate between: nothing to refine
        const long p = k > 0 ? sel[k - 1] : -1, n = k + 2 < sel.size() ? sel[k + 2] : -1;
        // A window is first scanned on a coarse subset of the check grid: one already beyond the
        // limit there is beyond it on the whole grid, and is split at the worst point seen
        // (most windows of the first passes are, and a full scan of them would be discarded);
        // one within it is scanned in full (and cached), which decides.
        IntervalResult coarse;
        const IntervalResult* found = cachedOrNull(p, sel[k], sel[k + 1], n);
        if (found == nullptr) {
          coarse = evalWindow(p, sel[k], sel[k + 1], n, std::numeric_limits<double>::infinity(),
                              kCoarseStride);
          found = coarse.ratio > limit ? &coarse : &scanned(p, sel[k], sel[k + 1], n);
        }
        const IntervalResult& r = *found;
        if (r.ratio <= limit) continue;
        long best = sel[k] + 1;
        double best_d = std::numeric_limits<double>::infinity();
        for (long c = sel[k] + 1; c < sel[k + 1]; ++c) {
          const double d = std::abs(cand_[static_cast<std::size_t>(c)].t_s - r.worst_t_s);
          if (d < best_d) {
            best_d = d;
            best = c;
          }
        }
        add.push_back(best);
      }
      if (add.empty()) break;
      sel.insert(sel.end(), add.begin(), add.end());
      std::sort(sel.begin(), sel.end());
    }
    prune(sel, limit);
    return sel;
  }

  // Drops each sample (not a switch) whose removal keeps the three affected windows within limit.
  void prune(std::vector<long>& sel, double limit) const {
    std::size_t i = 1;
    while (i + 1 < sel.size()) {
      if (cand_[static_cast<std::size_t>(sel[i])].hard) {
        ++i;
        continue;
      }
      auto at = [&](long k) -> long {
        if (k < 0 || k >= static_cast<long>(sel.size())) return -1;
        return sel[static_cast<std::size_t>(k)];
      };
      const long li = static_cast<long>(i);
      // Windows after removing sel[i]: (i-2, i-1 | i+1), (i-1 | i+1), (i-1 | i+1, i+2).
      bool ok = fits(at(li - 2), at(li - 1), at(li + 1), at(li + 2), limit,
                     cand_[static_cast<std::size_t>(sel[i])].frame.plan_time_ns);
      if (ok && li - 2 >= 0) ok = fits(at(li - 3), at(li - 2), at(li - 1), at(li + 1), limit);
      if (ok && li + 2 < static_cast<long>(sel.size())) {
        ok = fits(at(li - 1), at(li + 1), at(li + 2), at(li + 3), limit);
      }
      if (ok) {
        sel.erase(sel.begin() + li);
      } else {
        ++i;
      }
    }
  }

  std::vector<long> everyNth(int n) const {
    std::vector<long> sel;
    for (std::size_t i = 0; i < cand_.size(); ++i) {
      const Candidate& c = cand_[i];
      if (c.hard || (c.grid >= 0 && c.grid % n == 0)) sel.push_back(static_cast<long>(i));
    }
    return sel;
  }

  std::vector<long> segmentEnds() const {
    std::vector<long> sel;
    for (std::size_t i = 0; i < cand_.size(); ++i) {
      if (cand_[i].boundary || cand_[i].hard) sel.push_back(static_cast<long>(i));
    }
    return sel;
  }

 private:
  static constexpr long kCoarseStride = 4;

  const IntervalResult* cachedOrNull(long p, long a, long b, long n) const {
    const auto it = cache_.find(std::array<long, 4>{p, a, b, n});
    return it != cache_.end() ? &it->second : nullptr;
  }

  // Scans the window in full and remembers it (precondition: not in the cache).
  const IntervalResult& scanned(long p, long a, long b, long n) const {
    return cache_.emplace(std::array<long, 4>{p, a, b, n}, evalWindow(p, a, b, n)).first->second;
  }

  const IntervalResult& cached(long p, long a, long b, long n) const {
    const IntervalResult* r = cachedOrNull(p, a, b, n);
    return r != nullptr ? *r : scanned(p, a, b, n);
  }

  // Whether a window stays within limit; a window that does not is not scanned to its end (and
  // not cached), one that does is cached in full.
  // probe_ns: a time where the window most likely exceeds the limit (the dropped sample's),
  // checked first: a window beyond the limit there is beyond it, whatever the scan in time order
  // would find first.
  bool fits(long p, long a, long b, long n, double limit, std::int64_t probe_ns = -1) const {
    const std::array<long, 4> k{p, a, b, n};
    const auto it = cache_.find(k);
    if (it != cache_.end()) return it->second.ratio <= limit;
    if (probe_ns >= 0) {
      const auto& A = cand_[static_cast<std::size_t>(a)].frame;
      const auto& B = cand_[static_cast<std::size_t>(b)].frame;
      const auto j = std::lower_bound(dense_ns_.begin(), dense_ns_.end(), probe_ns);
      if (j != dense_ns_.end() && *j > A.plan_time_ns && *j < B.plan_time_ns) {
        const frames::TaskFrame* P = p >= 0 ? &cand_[static_cast<std::size_t>(p)].frame : nullptr;
        const frames::TaskFrame* N = n >= 0 ? &cand_[static_cast<std::size_t>(n)].frame : nullptr;
        frames::TaskFrame out;
        frames::FrameSpan(P, A, B, N).at(*j, out);
        Worst w;
        const std::size_t jj = static_cast<std::size_t>(j - dense_ns_.begin());
        if (accumulate(out, dense_[jj], static_cast<double>(*j) * 1e-9, &tol_, plan_.gazeOrigin_W(),
                       w) > limit)
          return false;
      }
    }
    const IntervalResult r = evalWindow(p, a, b, n, limit);
    if (r.ratio > limit) return false;
    cache_.emplace(k, r);
    return true;
  }

  const MotorPlan& plan_;
  const SamplingOptions& o_;
  Tolerance tol_;
  Workspace& ws_;
  std::vector<Candidate>& cand_;
  std::vector<std::int64_t>& dense_ns_;
  std::vector<frames::TaskFrame>& dense_;
  mutable std::map<std::array<long, 4>, IntervalResult> cache_;
};

}  // namespace

frames::TaskFrame FrameSampler::frameAt(const MotorPlan& plan, std::int64_t t_ns,
                                        double w_position) {
  PlanSample s;
  plan.evaluate(static_cast<double>(t_ns) * 1e-9, s, false);
  frames::TaskFrame f;
  f.plan_time_ns = t_ns;
  for (int i = 0; i < 2; ++i) {
    frames::ArmGoal& g = f.arm[i];
    g.active = s.arm[i].active;
    g.hand = s.arm[i].hand;
    g.p_WH = s.arm[i].p_WH;
    g.R_WH = s.arm[i].R_WH;
    g.w_position = w_position;
    g.w_orientation_H = s.arm[i].w_orientation_H;
  }
  f.gaze_active = s.gaze_active;
  f.p_WG = s.p_WG;
  return f;
}

std::vector<frames::TaskFrame> FrameSampler::sample(const MotorPlan& plan, const SamplingOptions& o,
                                                    SamplingReport& report) {
  if (!(o.rate_hz > 0.0) || !(o.check_rate_hz > 0.0) || !(o.tolerance_position_m > 0.0) ||
      !(o.tolerance_orientation_rad > 0.0) ||
      !(o.tolerance_margin > 0.0 && o.tolerance_margin <= 1.0) || o.every_n < 0) {
    throw MotorError("frame sampler: rates and tolerances must be > 0, margin in (0, 1], n >= 0");
  }
  Core core(plan, o);
  std::vector<long> sel;
  report = SamplingReport{};
  report.strategy = o.strategy;
  switch (o.strategy) {
    case SamplingStrategy::kSegmentEnds:
      sel = core.segmentEnds();
      break;
    case SamplingStrategy::kEveryNth:
      if (o.every_n > 0) {
        report.every_n = o.every_n;
        sel = core.everyNth(o.every_n);
      } else {
        report.every_n = 1;
        sel = core.everyNth(1);
        const long max_n = std::max<long>(1, static_cast<long>(core.candidates().size()));
        for (long n = 2; n <= max_n; ++n) {
          std::vector<long> s = core.everyNth(static_cast<int>(n));
          if (core.evalAll(s).ratio > o.tolerance_margin) break;
          report.every_n = static_cast<int>(n);
          sel = std::move(s);
        }
      }
      break;
    case SamplingStrategy::kAdaptive:
      sel = core.adaptive();
      break;
  }
  const IntervalResult total = core.evalAll(sel);
  report.samples = sel.size();
  report.worst = total.dev;
  report.within_tolerance = total.ratio <= 1.0;
  std::vector<frames::TaskFrame> out;
  out.reserve(sel.size());
  for (std::size_t i = 0; i < sel.size(); ++i) {
    frames::TaskFrame f = core.candidates()[static_cast<std::size_t>(sel[i])].frame;
    f.utterance_id = o.utterance_id;
    f.sequence = o.first_sequence + static_cast<std::uint32_t>(i);
    out.push_back(f);
  }
  return out;
}

Deviation FrameSampler::measure(const MotorPlan& plan, const std::vector<frames::TaskFrame>& fr,
                                double rate_hz) {
  Deviation d;
  if (fr.size() < 2 || !(rate_hz > 0.0)) return d;
  const std::int64_t t0 = fr.front().plan_time_ns, t1 = fr.back().plan_time_ns;
  const double step_ns = 1e9 / rate_hz;
  frames::TaskFrame out;
  Worst w;
  std::size_t k = 0;
  for (double tt = static_cast<double>(t0); tt <= static_cast<double>(t1); tt += step_ns) {
    const std::int64_t t = static_cast<std::int64_t>(std::llround(tt));
    while (k + 2 < fr.size() && fr[k + 1].plan_time_ns <= t) ++k;
    const frames::TaskFrame* P = k > 0 ? &fr[k - 1] : nullptr;
    const frames::TaskFrame* N = k + 2 < fr.size() ? &fr[k + 2] : nullptr;
    frames::interpolateFrames(P, fr[k], fr[k + 1], N, t, out);
    accumulate(out, frameAt(plan, t), static_cast<double>(t) * 1e-9, nullptr, plan.gazeOrigin_W(),
               w);
  }
  return w.dev;
}

}  // namespace coverbal::motor
