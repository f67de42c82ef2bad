#include "host/motor/ik_feasibility.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "host/motor/motor_error.hpp"
#include "shared/model/kinematics.hpp"

namespace coverbal::motor {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Seed score: metres per radian of held orientation error.
constexpr double kSeedMetrePerRad = 0.1;

thread_local IkFeasibility::PathStats g_last_stats;

// Held orientation error (rad) of R_cur against R_des on the held components.
double heldOrientationError(const Eigen::Quaterniond& R_des_in, const Eigen::Vector3d& held_H,
                            const Eigen::Quaterniond& R_cur) {
  const Eigen::Quaterniond R_des = R_des_in.normalized();
  const Eigen::Vector3d e_H =
      R_des.toRotationMatrix().transpose() * ik::orientationError(R_des, R_cur);
  double e2 = 0.0;
  for (int i = 0; i < 3; ++i)
    if (held_H[i] > 0.0) e2 += e_H[i] * e_H[i];
  return std::sqrt(e2);
}

// Warm starts are a few cm from the solution: a few Gauss-Newton steps, or it is not reachable.
// They stop at a quarter of the feasibility tolerances (enough to decide, and the pose is kept as
// asked when feasible).
ik::IkConfig warmConfig(const IkFeasibilityOptions& o) {
  ik::IkConfig c = o.ik;
  c.solve_max_iterations = std::min(c.solve_max_iterations, 20);
  c.solve_position_tolerance_m =
      std::max(c.solve_position_tolerance_m, 0.25 * o.position_tolerance_m);
  c.solve_orientation_tolerance_rad =
      std::max(c.solve_orientation_tolerance_rad, 0.25 * o.orientation_tolerance_rad);
  return c;
}

// Held-orientation solves from a warm start: its two seeds are the position's solution and the best
// table seed (solve()); the solver's own restarts from fixed joint offsets add nothing to them
// but iterations (a held orientation beyond the arm ran all of them, most of checkPath's time).
ik::IkConfig heldConfig(const IkFeasibilityOptions& o) {
  ik::IkConfig c = warmConfig(o);
  c.solve_restarts = 0;
  return c;
}

double cost(const FeasibilityResult& r) {
  return r.position_error_m + kSeedMetrePerRad * r.orientation_error_rad;
}

}  // namespace

IkFeasibility::IkFeasibility(const model::RobotModel& model, const IkFeasibilityOptions& options)
    : model_(model),
      options_(options),
      solver_(model_, options.ik),
      solver_warm_(model_, warmConfig(options)),
      solver_held_(model_, heldConfig(options)),
      workspace_(model_, options.workspace) {
  const IkFeasibilityOptions& o = options_;
  if (!(o.position_tolerance_m > 0.0) || !(o.orientation_tolerance_rad > 0.0) ||
      !(o.held_weight_fraction > 0.0 && o.held_weight_fraction <= 1.0) || o.seed_samples < 100 ||
      !(o.seed_cell_m > 0.0) || o.seeds_per_cell < 1 || o.attempts < 1 || o.attempts > 4 ||
      o.path_stride < 1) {
    throw MotorError(
        "IK feasibility: tolerances and cell size must be > 0, held_weight_fraction in (0, 1], "
        ">= 100 seed samples, >= 1 seed per cell, 1..4 attempts, path_stride >= 1");
  }
  for (int s = 0; s < 2; ++s) {
    const model::ArmChain& chain = model_.arm(static_cast<model::Side>(s));
    const std::vector<double>& rest = s == 0 ? o.rest_left_rad : o.rest_right_rad;
    if (!rest.empty() && rest.size() != static_cast<std::size_t>(model::kArmDof)) {
      throw MotorError("IK feasibility: a rest configuration needs " +
                       std::to_string(model::kArmDof) + " joint values per arm");
    }
    for (int j = 0; j < model::kArmDof; ++j) {
      const auto& lim = chain.limits[static_cast<std::size_t>(j)];
      rest_q_[s][j] = rest.empty() ? 0.5 * (lim.lower_rad + lim.upper_rad)
                                   : std::clamp(rest[static_cast<std::size_t>(j)], lim.lower_rad,
                                                lim.upper_rad);
    }
  }
  // Seed table: joint-limited (inside the IK's margin), collision-free configurations.
  std::mt19937_64 rng(o.random_seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  ik::IkData data(model_);
  data.q_arm = rest_q_;
  const double margin = o.ik.position_margin_rad;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(kInf), hi = Eigen::Vector3d::Constant(-kInf);
  for (int s = 0; s < 2; ++s) {
    const model::Side side = static_cast<model::Side>(s);
    const model::ArmChain& chain = model_.arm(side);
    data.q_arm = rest_q_;
    for (int k = 0; k < o.seed_samples; ++k) {
      model::ArmJoints q;
      for (int j = 0; j < model::kArmDof; ++j) {
        const auto& lim = chain.limits[static_cast<std::size_t>(j)];
        q[j] = lim.lower_rad + margin + unit(rng) * (lim.upper_rad - lim.lower_rad - 2 * margin);
      }
      data.q_arm[s] = q;
      solver_.updateKinematics(data);
      if (solver_.minClearance(side, data) < solver_.config().collision_clearance_m) continue;
      const Eigen::Isometry3d& X = data.robot.arm[s].X_WT;
      seeds_[s].push_back({q, X.translation(), Eigen::Quaterniond(X.linear()).normalized()});
      lo = lo.cwiseMin(X.translation());
      hi = hi.cwiseMax(X.translation());
    }
    if (seeds_[s].empty()) {
      throw MotorError("IK feasibility: no collision-free configuration of the " +
                       std::string(s == 0 ? "left" : "right") + " arm in " +
                       std::to_string(o.seed_samples) + " samples");
    }
  }
  // The rest configuration is a seed too (every movement starts or ends there).
  for (int s = 0; s < 2; ++s) {
    data.q_arm = rest_q_;
    solver_.updateKinematics(data);
    const Eigen::Isometry3d& X = data.robot.arm[s].X_WT;
    seeds_[s].push_back({rest_q_[s], X.translation(), Eigen::Quaterniond(X.linear()).normalized()});
    lo = lo.cwiseMin(X.translation());
    hi = hi.cwiseMax(X.translation());
  }
  grid_min_ = lo;
  for (int a = 0; a < 3; ++a)
    grid_n_[static_cast<std::size_t>(a)] =
        std::max(1, static_cast<int>(std::ceil((hi[a] - lo[a]) / o.seed_cell_m + 1e-9)));
  const std::size_t ncells = static_cast<std::size_t>(grid_n_[0]) *
                             static_cast<std::size_t>(grid_n_[1]) *
                             static_cast<std::size_t>(grid_n_[2]);
  for (int s = 0; s < 2; ++s) {
    cells_[s].assign(ncells, {});
    const int rest = static_cast<int>(seeds_[s].size()) - 1;
    cells_[s][static_cast<std::size_t>(cellOf(seeds_[s].back().p_WH))].push_back(rest);
    for (int i = 0; i < rest; ++i) {
      auto& c =
          cells_[s][static_cast<std::size_t>(cellOf(seeds_[s][static_cast<std::size_t>(i)].p_WH))];
      if (static_cast<int>(c.size()) < o.seeds_per_cell) c.push_back(i);
    }
  }
}

int IkFeasibility::cellOf(const Eigen::Vector3d& p) const {
  int idx = 0;
  for (int a = 0; a < 3; ++a) {
    const int n = grid_n_[static_cast<std::size_t>(a)];
    const double u = (p[a] - grid_min_[a]) / options_.seed_cell_m;
    const int i = std::isfinite(u) ? std::clamp(static_cast<int>(std::floor(u)), 0, n - 1) : 0;
    idx = idx * n + i;
  }
  return idx;
}

IkFeasibility::Query IkFeasibility::makeQuery(const Eigen::Vector3d& p_WH,
                                              const Eigen::Quaterniond& R_WH,
                                              const Eigen::Vector3d& w) const {
  Query q;
  q.target.p_WH = p_WH;
  q.target.R_WH = R_WH;
  q.target.w_position = 1.0;
  const double wmax = w.allFinite() ? w.maxCoeff() : 0.0;
  for (int i = 0; i < 3; ++i) {
    const bool held = wmax > 0.0 && w[i] >= options_.held_weight_fraction * wmax;
    q.held_H[i] = held ? 1.0 : 0.0;
    q.orientation_held = q.orientation_held || held;
  }
  q.target.w_orientation_H = q.held_H;
  return q;
}

int IkFeasibility::bestSeeds(model::Side side, const Query& q, int count,
                             std::array<int, 4>& out) const {
  const int s = model::index(side);
  const Eigen::Vector3d& p = q.target.p_WH;
  // The asked point's cube, then rings of cubes around it until there are enough candidates.
  std::array<int, 3> c{};
  {
    int idx = cellOf(p);
    for (int a = 2; a >= 0; --a) {
      c[static_cast<std::size_t>(a)] = idx % grid_n_[static_cast<std::size_t>(a)];
      idx /= grid_n_[static_cast<std::size_t>(a)];
    }
  }
  const int max_ring = std::max({grid_n_[0], grid_n_[1], grid_n_[2]});
  std::array<double, 4> best_cost;
  best_cost.fill(kInf);
  out.fill(-1);
  int found = 0;
  for (int ring = 0; ring <= max_ring && found < count; ++ring) {
    for (int i = c[0] - ring; i <= c[0] + ring; ++i)
      for (int j = c[1] - ring; j <= c[1] + ring; ++j)
        for (int k = c[2] - ring; k <= c[2] + ring; ++k) {
          if (std::max({std::abs(i - c[0]), std::abs(j - c[1]), std::abs(k - c[2])}) != ring)
            continue;  // the shell of this ring only
          if (i < 0 || j < 0 || k < 0 || i >= grid_n_[0] || j >= grid_n_[1] || k >= grid_n_[2])
            continue;
          const auto& cell =
              cells_[s][static_cast<std::size_t>((i * grid_n_[1] + j) * grid_n_[2] + k)];
          for (int idx : cell) {
            const Seed& sd = seeds_[s][static_cast<std::size_t>(idx)];
            const double e =
                (sd.p_WH - p).norm() +
                (q.orientation_held
                     ? kSeedMetrePerRad * heldOrientationError(q.target.R_WH, q.held_H, sd.R_WH)
                     : 0.0);
            // Insertion into the best `count`.
            for (int m = 0; m < count; ++m) {
              if (e < best_cost[static_cast<std::size_t>(m)]) {
                for (int n = count - 1; n > m; --n) {
                  best_cost[static_cast<std::size_t>(n)] =
                      best_cost[static_cast<std::size_t>(n - 1)];
                  out[static_cast<std::size_t>(n)] = out[static_cast<std::size_t>(n - 1)];
                }
                best_cost[static_cast<std::size_t>(m)] = e;
                out[static_cast<std::size_t>(m)] = idx;
                break;
              }
            }
            ++found;
          }
        }
  }
  return std::min(found, count);
}

void IkFeasibility::solve(model::Side side, const Query& q, bool warm, bool with_orientation,
                          ik::IkData& data, FeasibilityResult& r, int& iterations,
                          bool others_current) const {
  const int s = model::index(side);
  const ik::IkSolver& solver = warm ? solver_warm_ : solver_;
  const ik::IkSolver& held_solver = warm ? solver_held_ : solver_;
  // 1. The position, within the joint limits and out of collision. Its solution is the warm
  //    start of the next pose (continuity along the movement).
  ik::ArmTarget pos = q.target;
  pos.w_orientation_H.setZero();
  const ik::SolveResult sr = solver.solveArm(side, pos, data, others_current);
  iterations += sr.iterations;
  const Eigen::Isometry3d& X = data.robot.arm[s].X_WT;  // solveArm leaves FK of the final q
  r = FeasibilityResult{};
  r.R_WH = q.target.R_WH;
  r.position_error_m = (q.target.p_WH - X.translation()).norm();
  if (r.position_error_m > options_.position_tolerance_m) {
    r.feasible = false;
    r.p_WH = X.translation();  // the nearest reachable position the solver found
    if (sr.last_status == ik::IkStatus::kCollisionLimited ||
        sr.min_clearance_m < solver_.config().collision_clearance_m + 0.005) {
      r.reason = "self-collision (torso, head or the other arm at rest)";
    } else {
      const FeasibilityResult w =
          workspace_.check(side, q.target.p_WH, q.target.R_WH, pos.w_orientation_H);
      r.reason = !w.feasible ? w.reason : "joint limits";
    }
    return;
  }
  r.p_WH = q.target.p_WH;
  if (!with_orientation || !q.orientation_held) return;
  // 2. The held orientation components at that position: from the position's solution, and
  //    for a warm start also from the best table seed (the chain of position solves may have
  //    drifted along the arm's null space to another elbow swivel). A success continues from the
  //    pose found, so the next poses follow the orientation's branch.
  const model::ArmJoints q_pos = data.q_arm[s];
  // The position dominates (×5 per row): the orientation may not be bought by moving the wrist.
  ik::ArmTarget held = q.target;
  held.w_position = 25.0;
  double best_oe = kInf;
  for (int attempt = 0; attempt < (warm ? 2 : 1); ++attempt) {
    if (attempt == 1) {
      std::array<int, 4> seeds{};
      if (bestSeeds(side, q, 1, seeds) < 1) break;
      data.q_arm[s] = seeds_[s][static_cast<std::size_t>(seeds[0])].q;
    }
    const ik::SolveResult so = held_solver.solveArm(side, held, data, true);
    iterations += so.iterations;
    const Eigen::Isometry3d& Xo = data.robot.arm[s].X_WT;
    const double oe =
        heldOrientationError(q.target.R_WH, q.held_H, Eigen::Quaterniond(Xo.linear()));
    const double pe = (q.target.p_WH - Xo.translation()).norm();
    if (oe <= options_.orientation_tolerance_rad && pe <= options_.position_tolerance_m) return;
    best_oe = std::min(best_oe, oe);
  }
  data.q_arm[s] = q_pos;
  // Reported, not projected: the position is kept and the target's weighted IK trades the
  // orientation components by their weights.
  r.feasible = false;
  r.position_reachable = true;
  r.orientation_error_rad = best_oe;
  r.reason = "orientation not reachable at this position";
}

FeasibilityResult IkFeasibility::check(model::Side side, const Eigen::Vector3d& p_WH,
                                       const Eigen::Quaterniond& R_WH,
                                       const Eigen::Vector3d& w_orientation_H) const {
  if (!p_WH.allFinite() || !R_WH.coeffs().allFinite() || !(R_WH.norm() > 1e-6)) {
    FeasibilityResult r = workspace_.check(side, p_WH, R_WH, w_orientation_H);
    r.feasible = false;
    r.reason = "not finite";
    return r;
  }
  const int s = model::index(side);
  const Query q = makeQuery(p_WH, R_WH, w_orientation_H);
  ik::IkData data(model_);
  data.q_arm = rest_q_;
  std::array<int, 4> seeds{};
  const int n = bestSeeds(side, q, options_.attempts, seeds);
  FeasibilityResult best;
  best.feasible = false;
  best.position_error_m = kInf;
  int iterations = 0;
  for (int k = 0; k < n; ++k) {
    data.q_arm[s] = seeds_[s][static_cast<std::size_t>(seeds[static_cast<std::size_t>(k)])].q;
    FeasibilityResult r;
    solve(side, q, false, true, data, r, iterations);
    if (r.feasible || cost(r) < cost(best)) best = r;
    if (r.feasible) break;
  }
  return best;
}

void IkFeasibility::checkPath(model::Side side, const std::vector<PoseQuery>& poses,
                              std::vector<FeasibilityResult>& out) const {
  const int s = model::index(side);
  const std::size_t n = poses.size();
  out.assign(n, FeasibilityResult{});
  PathStats stats;
  if (n == 0) {
    g_last_stats = stats;
    return;
  }
  ik::IkData data(model_);
  data.q_arm = rest_q_;
  std::vector<model::ArmJoints> q_sol(n, model::ArmJoints::Zero());
  std::vector<char> solved(n, 0);

  // Solves pose i, warm-started from the solution of pose `from` (kNone: from the table); falls
  // back to the table seeds when the warm start does not reach it.
  // A pose that repeats `from` exactly (a hold: its start and end, and the scan poses between),
  // where `from`'s position was reached, is not solved again: its position is reached by `from`'s
  // solution (joints within the limits, out of collision), and a key pose takes the full check of
  // the key pose the repetition began with (key_of), which solving it again would repeat.
  constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();
  std::vector<std::size_t> key_of(n, kNone);  // the full key check that applies to pose i
  auto samePose = [&](std::size_t i, std::size_t j) {
    const PoseQuery &a = poses[i], &b = poses[j];
    return a.p_WH == b.p_WH && a.R_WH.coeffs() == b.R_WH.coeffs() &&
           a.w_orientation_H == b.w_orientation_H;
  };
  // After the first solve on `data` only this arm's joints change: later solves update its
  // kinematics alone.
  bool solved_before = false;
  auto solveAt = [&](std::size_t i, std::size_t from, bool table_fallback) {
    const model::ArmJoints* warm = from != kNone ? &q_sol[from] : nullptr;
    if (from != kNone && (out[from].feasible || out[from].position_reachable) &&
        samePose(i, from) && (!poses[i].key || key_of[from] != kNone)) {
      if (poses[i].key) {
        out[i] = out[key_of[from]];
      } else {
        out[i] = FeasibilityResult{};
        out[i].p_WH = poses[i].p_WH;
        out[i].R_WH = poses[i].R_WH;
        out[i].position_error_m = out[from].position_error_m;
      }
      q_sol[i] = q_sol[from];
      key_of[i] = key_of[from];
      solved[i] = 1;
      return;
    }
    key_of[i] = poses[i].key ? i : kNone;
    const PoseQuery& pq = poses[i];
    if (!pq.p_WH.allFinite() || !pq.R_WH.coeffs().allFinite()) {
      out[i] = check(side, pq.p_WH, pq.R_WH, pq.w_orientation_H);
      q_sol[i] = warm != nullptr ? *warm : rest_q_[s];
      solved[i] = 1;
      return;
    }
    const Query q = makeQuery(pq.p_WH, pq.R_WH, pq.w_orientation_H);
    FeasibilityResult best;
    best.position_error_m = kInf;
    best.feasible = false;
    if (warm != nullptr) {
      data.q_arm[s] = *warm;
      solve(side, q, true, pq.key, data, best, stats.iterations, solved_before);
      solved_before = true;
      ++stats.solves;
      q_sol[i] = data.q_arm[s];
    }
    // The table is for positions the warm start does not reach (another IK branch may); an
    // orientation shortfall at a reached position is the answer.
    const bool position_failed = best.position_error_m > options_.position_tolerance_m;
    if (!best.feasible && (warm == nullptr || (table_fallback && position_failed))) {
      std::array<int, 4> seeds{};
      const int m = bestSeeds(side, q, options_.attempts, seeds);
      for (int k = 0; k < m; ++k) {
        data.q_arm[s] = seeds_[s][static_cast<std::size_t>(seeds[static_cast<std::size_t>(k)])].q;
        FeasibilityResult r;
        solve(side, q, false, pq.key, data, r, stats.iterations, solved_before);
        solved_before = true;
        ++stats.solves;
        if (r.feasible || cost(r) < cost(best)) {
          best = r;
          q_sol[i] = data.q_arm[s];
        }
        if (r.feasible) break;
      }
    }
    out[i] = best;
    solved[i] = 1;
  };

  // Pass 1: the pre-filter on every pose; IK on the stride, the ends, key poses and every pose
  // the pre-filter rejects, each warm-started from the previous solution.
  std::vector<char> pre_ok(n, 1);
  for (std::size_t i = 0; i < n; ++i)
    pre_ok[i] = i > 0 && samePose(i, i - 1)  // a hold repeats its pose: the same answer
                    ? pre_ok[i - 1]
                    : workspace_.check(side, poses[i].p_WH, poses[i].R_WH, poses[i].w_orientation_H)
                          .feasible;
  const std::size_t stride = static_cast<std::size_t>(options_.path_stride);
  // The table is tried where a warm start fails on entering an unreachable stretch (another
  // branch of the IK may reach it), not again inside it.
  std::size_t last = kNone;
  for (std::size_t i = 0; i < n; ++i) {
    if (!(i % stride == 0 || i + 1 == n || poses[i].key || !pre_ok[i])) continue;
    solveAt(i, last, last == kNone || out[last].feasible || out[last].position_reachable);
    last = i;
  }
  // Pass 2: the gaps between a reachable and an unreachable check are solved pose by pose (the
  // stretch's exact ends); inside an unreachable stretch the correction (reachable − asked) is
  // interpolated between the checks, like MotorPlan::evaluate does between scan times.
  auto reachable = [&](std::size_t k) { return out[k].feasible || out[k].position_reachable; };
  std::size_t a = 0;
  while (a < n) {
    std::size_t b = a + 1;
    while (b < n && !solved[b]) ++b;
    if (b >= n) break;
    if (b > a + 1 && reachable(a) != reachable(b)) {
      for (std::size_t i = a + 1; i < b; ++i) solveAt(i, i - 1, reachable(i - 1));
    } else if (b > a + 1 && !reachable(a)) {
      const Eigen::Vector3d dpa = out[a].p_WH - poses[a].p_WH, dpb = out[b].p_WH - poses[b].p_WH;
      const Eigen::Quaterniond dRa = out[a].R_WH * poses[a].R_WH.conjugate();
      const Eigen::Quaterniond dRb = out[b].R_WH * poses[b].R_WH.conjugate();
      for (std::size_t i = a + 1; i < b; ++i) {
        const double u = static_cast<double>(i - a) / static_cast<double>(b - a);
        FeasibilityResult& r = out[i];
        r = out[u < 0.5 ? a : b];
        const Eigen::Vector3d dp = (1.0 - u) * dpa + u * dpb;
        r.p_WH = poses[i].p_WH + dp;
        r.R_WH = (dRa.slerp(u, dRb) * poses[i].R_WH).normalized();
        r.position_error_m = dp.norm();
        solved[i] = 1;
      }
    }
    a = b;
  }
  // Poses between two reachable IK checks that passed the pre-filter.
  for (std::size_t i = 0; i < n; ++i) {
    if (solved[i]) continue;
    out[i] = FeasibilityResult{};
    out[i].p_WH = poses[i].p_WH;
    out[i].R_WH = poses[i].R_WH;
  }
  g_last_stats = stats;
}

IkFeasibility::PathStats IkFeasibility::lastPathStats() {
  return g_last_stats;
}

}  // namespace coverbal::motor
