#include "sim/plant/plant.hpp"

#include <Simbody.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

namespace coverbal::sim {

namespace {

constexpr double kTwoPi = 6.283185307179586;

// Placeholder for links without <inertial>: Simbody cannot articulate a massless terminal body.
constexpr double kPlaceholderMass_kg = 1e-3;
constexpr double kPlaceholderInertia_kgm2 = 1e-7;

SimTK::Transform toTransform(const urdf::Pose& p) {
  const SimTK::Quaternion q(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z);  // normalises
  return SimTK::Transform(SimTK::Rotation(q),
                          SimTK::Vec3(p.position.x, p.position.y, p.position.z));
}

Eigen::Isometry3d toIsometry(const SimTK::Transform& X) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  const SimTK::Quaternion q = X.R().convertRotationToQuaternion();
  out.linear() = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).toRotationMatrix();
  out.translation() = Eigen::Vector3d(X.p()[0], X.p()[1], X.p()[2]);
  return out;
}

// URDF <inertial>: mass m, COM frame I at X_LI in the link frame L, inertia about the COM in I.
// Simbody wants the mass, the COM in L and the inertia about L's origin, in L:
//   I_Lcom = R_LI I_I R_LI^T, then shifted by the parallel-axis theorem to L's origin.
SimTK::MassProperties massProperties(const urdf::Link& link, std::vector<std::string>& notes) {
  if (!link.inertial || !(link.inertial->mass > 0.0)) {
    notes.push_back("link '" + link.name + "' has no mass in the URDF; the plant gives it a " +
                    std::to_string(kPlaceholderMass_kg) + " kg placeholder");
    return SimTK::MassProperties(kPlaceholderMass_kg, SimTK::Vec3(0),
                                 SimTK::Inertia(kPlaceholderInertia_kgm2));
  }
  const urdf::Inertial& in = *link.inertial;
  const Eigen::Quaterniond q_LI(in.origin.rotation.w, in.origin.rotation.x, in.origin.rotation.y,
                                in.origin.rotation.z);
  const Eigen::Matrix3d R_LI = q_LI.normalized().toRotationMatrix();
  Eigen::Matrix3d I_I;
  I_I << in.ixx, in.ixy, in.ixz,  //
      in.ixy, in.iyy, in.iyz,     //
      in.ixz, in.iyz, in.izz;
  Eigen::Matrix3d I_L = R_LI * I_I * R_LI.transpose();
  I_L = 0.5 * (I_L + I_L.transpose()).eval();  // exactly symmetric for Simbody's check
  const SimTK::Vec3 p_LC(in.origin.position.x, in.origin.position.y, in.origin.position.z);
  const SimTK::Inertia I_com(I_L(0, 0), I_L(1, 1), I_L(2, 2), I_L(0, 1), I_L(0, 2), I_L(1, 2));
  return SimTK::MassProperties(in.mass, p_LC, I_com.shiftFromMassCenter(p_LC, in.mass));
}

// Gravity and the passive joint forces of every actuated joint in one element (one pass instead
// of one force element per effect and joint): gravity m g at each moving body's centre of mass
// (what Force::Gravity applies, without its per-evaluation cache bookkeeping, which cost more
// than the forces themselves), URDF viscous damping -b u, Coulomb friction smoothed as
// -f tanh(u / v_s), and the end stops at the URDF limits as a Hunt-Crossley penalty
// k x (1 + c x_dot) on the penetration x (the same law as Force::MobilityLinearStop).
// State vectors are read through SimbodyMatterSubsystem's (out-of-line) accessors: State's
// inline ones compile StateImpl internals into this file, which must match the library's build
// exactly (they do not with the Debian package: a crash in ListOfDependents).
struct JointForceParams {
  const SimTK::SimbodyMatterSubsystem* matter = nullptr;
  // Gravity on every moving body: mass and centre of mass in the body frame (m).
  std::vector<SimTK::MobilizedBodyIndex> gravity_body;
  std::vector<double> gravity_mass;
  std::vector<SimTK::Vec3> gravity_com_B;
  SimTK::Vec3 g_G{0.0, 0.0, 0.0};     // m/s^2 in Ground (= W)
  std::vector<int> q_index, u_index;  // into the state's q and u (filled after realizeTopology)
  std::vector<double> lower, upper, stiffness, damping, friction;
  double dissipation = 0.0;
  double inv_smoothing = 10.0;
};

class JointForces : public SimTK::Force::Custom::Implementation {
 public:
  explicit JointForces(const JointForceParams& p) : p_(p) {}
  void calcForce(const SimTK::State& s, SimTK::Vector_<SimTK::SpatialVec>& body_forces,
                 SimTK::Vector_<SimTK::Vec3>&, SimTK::Vector& mobility_forces) const override {
    for (std::size_t b = 0; b < p_.gravity_body.size(); ++b) {
      const SimTK::Rotation& R_GB =
          p_.matter->getMobilizedBody(p_.gravity_body[b]).getBodyTransform(s).R();
      const SimTK::Vec3 p_BoBcm_G = R_GB * p_.gravity_com_B[b];
      const SimTK::Vec3 f_G = p_.gravity_mass[b] * p_.g_G;
      body_forces[p_.gravity_body[b]] += SimTK::SpatialVec(p_BoBcm_G % f_G, f_G);
    }
    const SimTK::Vector& q = p_.matter->getQ(s);
    const SimTK::Vector& u = p_.matter->getU(s);
    for (std::size_t i = 0; i < p_.q_index.size(); ++i) {
      const double qi = q[p_.q_index[i]];
      const double ui = u[p_.u_index[i]];
      double f = -p_.damping[i] * ui - p_.friction[i] * std::tanh(ui * p_.inv_smoothing);
      if (qi > p_.upper[i]) {
        const double x = qi - p_.upper[i];
        f -= p_.stiffness[i] * x * (1.0 + p_.dissipation * std::max(0.0, ui));
      } else if (qi < p_.lower[i]) {
        const double x = p_.lower[i] - qi;
        f += p_.stiffness[i] * x * (1.0 + p_.dissipation * std::max(0.0, -ui));
      }
      mobility_forces[p_.u_index[i]] += f;
    }
  }
  SimTK::Real calcPotentialEnergy(const SimTK::State& s) const override {
    double e = 0.0;
    for (std::size_t b = 0; b < p_.gravity_body.size(); ++b) {
      const SimTK::Transform& X_GB =
          p_.matter->getMobilizedBody(p_.gravity_body[b]).getBodyTransform(s);
      e -= p_.gravity_mass[b] * ~p_.g_G * (X_GB * p_.gravity_com_B[b]);
    }
    const SimTK::Vector& q = p_.matter->getQ(s);
    for (std::size_t i = 0; i < p_.q_index.size(); ++i) {
      const double qi = q[p_.q_index[i]];
      const double x = qi > p_.upper[i]   ? qi - p_.upper[i]
                       : qi < p_.lower[i] ? p_.lower[i] - qi
                                          : 0.0;
      e += 0.5 * p_.stiffness[i] * x * x;
    }
    return e;
  }

 private:
  const JointForceParams& p_;  // owned by Plant::Impl, which outlives the system's forces
};

}  // namespace

struct Plant::Impl {
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter{system};
  SimTK::GeneralForceSubsystem forces{system};
  SimTK::Force::DiscreteForces drive_torque{forces, matter};
  std::vector<SimTK::MobilizedBody> joint_mobod;  // model.joints() order
  std::vector<double> lower, upper;
  std::map<std::string, SimTK::MobilizedBodyIndex, std::less<>> link_body;
  std::unique_ptr<SimTK::Integrator> integrator;  // null: the plant's own fixed-step RK3
  // The plant's own fixed-step RK3 (IntegratorKind::kRungeKutta3): the state and the stage
  // buffers (q, u and their derivatives at the three stages), preallocated.
  SimTK::State state;
  std::vector<double> q0, u0, qd1, ud1, qd2, ud2, qd3, ud3;
  mutable SimTK::State scratch;  // for linkPoseAt

  SimTK::State& current() { return integrator ? integrator->updAdvancedState() : state; }
  const SimTK::State& current() const {
    return integrator ? integrator->getAdvancedState() : state;
  }
  // One evaluation of the dynamics at (q, u): qdot and udot into qd, ud (which may alias q,
  // u: the inputs are read first). Writes the state's q and u in place (one invalidation each)
  // and realizes through Acceleration.
  // The time is left alone: nothing in the plant depends on it (gravity, joint forces and the
  // held torque are autonomous), and a new time would invalidate Stage::Time and re-realize it
  // at every stage; step() sets the time once per step.
  void derivatives(const double* q, const double* u, double* qd, double* ud) {
    SimTK::Vector& Q = matter.updQ(state);
    for (int i = 0; i < Q.size(); ++i) Q[i] = q[i];
    SimTK::Vector& U = matter.updU(state);
    for (int i = 0; i < U.size(); ++i) U[i] = u[i];
    system.realize(state, SimTK::Stage::Acceleration);
    const SimTK::Vector& QD = matter.getQDot(state);
    for (int i = 0; i < QD.size(); ++i) qd[i] = QD[i];
    const SimTK::Vector& UD = matter.getUDot(state);
    for (int i = 0; i < UD.size(); ++i) ud[i] = UD[i];
  }
  bool clamped_last_step = false;
  JointForceParams joint_forces;
  SimTK::Vector tau_u;  // drive torques by mobility, preallocated
};

Plant::Plant(const model::RobotModel& model, const std::string& urdf_path, const SimConfig& config)
    : impl_(std::make_unique<Impl>()) {
  std::ifstream in(urdf_path, std::ios::binary);
  if (!in) throw PlantError(urdf_path + ": error: cannot open the URDF for the plant");
  std::ostringstream xml;
  xml << in.rdbuf();
  const urdf::ModelInterfaceSharedPtr urdf = urdf::parseURDF(xml.str());
  if (!urdf) throw PlantError(urdf_path + ": error: urdfdom rejected the URDF");
  if (urdf->getRoot()->name != model.baseLink())
    throw PlantError(urdf_path + ": error: the URDF's root link '" + urdf->getRoot()->name +
                     "' is not the model's base '" + model.baseLink() +
                     "' (was the model loaded from "
                     "another file?)");
  if (!(config.servo_rate_hz > 0.0)) throw PlantError("sim config: servo_rate_hz must be > 0");
  step_s_ = 1.0 / config.servo_rate_hz;
  num_joints_ = model.numJoints();
  Impl& m = *impl_;
  m.joint_mobod.resize(static_cast<std::size_t>(num_joints_));
  std::vector<bool> found(static_cast<std::size_t>(num_joints_), false);

  // The fixed torso: welded to Ground with W = Ground.
  const urdf::Link& root = *urdf->getRoot();
  SimTK::MobilizedBody::Weld torso(m.matter.Ground(), SimTK::Transform(),
                                   SimTK::Body::Rigid(massProperties(root, notes_)),
                                   SimTK::Transform());
  m.link_body[root.name] = torso.getMobilizedBodyIndex();

  // Depth-first over the URDF tree, children in name order so the build is reproducible.
  struct Pending {
    const urdf::Link* link;
    SimTK::MobilizedBody body;
  };
  std::vector<Pending> stack{{&root, torso}};
  while (!stack.empty()) {
    Pending p = stack.back();
    stack.pop_back();
    std::vector<urdf::JointSharedPtr> children = p.link->child_joints;
    std::sort(children.begin(), children.end(),
              [](const auto& a, const auto& b) { return a->name > b->name; });
    for (const auto& j : children) {
      const urdf::LinkConstSharedPtr child = urdf->getLink(j->child_link_name);
      const SimTK::Transform X_PJ = toTransform(j->parent_to_joint_origin_transform);
      const SimTK::Body::Rigid body(massProperties(*child, notes_));
      const int idx = model.jointIndex(j->name);
      SimTK::MobilizedBody mob;
      if (idx >= 0) {
        // Pin rotates about z of F (on the parent) and M (on the child). With R_JF taking z onto
        // the URDF axis: X_PC(q) = X_PJ R_JF Rz(q) R_JF^T = X_PJ Rot(axis, q), the URDF's motion.
        const SimTK::UnitVec3 axis(j->axis.x, j->axis.y, j->axis.z);
        const SimTK::Rotation R_JF(axis, SimTK::ZAxis);
        mob = SimTK::MobilizedBody::Pin(p.body, X_PJ * SimTK::Transform(R_JF), body,
                                        SimTK::Transform(R_JF));
        m.joint_mobod[static_cast<std::size_t>(idx)] = mob;
        found[static_cast<std::size_t>(idx)] = true;
      } else {
        if (j->type != urdf::Joint::FIXED)
          notes_.push_back("joint '" + j->name +
                           "' is not an actuated joint of the model; the plant welds it at 0");
        mob = SimTK::MobilizedBody::Weld(p.body, X_PJ, body, SimTK::Transform());
      }
      m.link_body[child->name] = mob.getMobilizedBodyIndex();
      stack.push_back({child.get(), mob});
    }
  }
  for (int i = 0; i < num_joints_; ++i)
    if (!found[static_cast<std::size_t>(i)])
      throw PlantError(urdf_path + ": error: model joint '" +
                       model.joints()[static_cast<std::size_t>(i)].name +
                       "' is not in the URDF tree");

  // Effective inertia per joint: the largest mass-matrix diagonal over q = 0 (clamped into the
  // limits) and a fixed pseudo-random sample of the joint space, the worst case a drive is tuned
  // for (a shoulder's yaw sees ten times more inertia with the elbow bent than with it straight).
  for (const auto& j : model.joints()) {
    m.lower.push_back(j.limits.lower_rad);
    m.upper.push_back(j.limits.upper_rad);
  }
  {
    SimTK::State s = m.system.realizeTopology();
    inertia_.assign(static_cast<std::size_t>(num_joints_), 0.0);
    std::uint64_t lcg = 0x9E3779B97F4A7C15ull;  // fixed seed: the same gains on every run
    SimTK::Matrix M;
    for (int sample = 0; sample < 65; ++sample) {
      for (int i = 0; i < num_joints_; ++i) {
        const auto k = static_cast<std::size_t>(i);
        double q = std::clamp(0.0, m.lower[k], m.upper[k]);
        if (sample > 0) {
          lcg = lcg * 6364136223846793005ull + 1442695040888963407ull;
          const double u = static_cast<double>(lcg >> 11) * (1.0 / 9007199254740992.0);
          q = m.lower[k] + u * (m.upper[k] - m.lower[k]);
        }
        m.joint_mobod[k].setOneQ(s, SimTK::MobilizerQIndex(0), q);
      }
      m.system.realize(s, SimTK::Stage::Position);
      m.matter.calcM(s, M);
      for (int i = 0; i < num_joints_; ++i) {
        const int u = m.joint_mobod[static_cast<std::size_t>(i)].getFirstUIndex(s);
        inertia_[static_cast<std::size_t>(i)] =
            std::max(inertia_[static_cast<std::size_t>(i)], M(u, u));
      }
    }
  }

  const double w_stop = kTwoPi * config.stop_frequency_hz;
  JointForceParams& jf = m.joint_forces;
  jf.matter = &m.matter;
  jf.dissipation = config.stop_dissipation_s_rad;
  jf.inv_smoothing = 1.0 / config.friction_smoothing_rad_s;
  for (int i = 0; i < num_joints_; ++i) {
    const auto& lim = model.joints()[static_cast<std::size_t>(i)].limits;
    const double k = inertia_[static_cast<std::size_t>(i)] * w_stop * w_stop;
    stop_k_.push_back(k);
    jf.lower.push_back(lim.lower_rad);
    jf.upper.push_back(lim.upper_rad);
    jf.stiffness.push_back(k);
    jf.damping.push_back(lim.damping_Nms_rad);
    jf.friction.push_back(config.use_friction ? lim.friction_Nm : 0.0);
  }
  // Gravity (along -z of W) on every body that moves: the torso is welded to Ground.
  jf.g_G = SimTK::Vec3(0.0, 0.0, -config.gravity_m_s2);
  const SimTK::MobilizedBodyIndex torso_index = m.link_body.at(root.name);
  for (SimTK::MobilizedBodyIndex b(1); b < m.matter.getNumBodies(); ++b) {
    if (b == torso_index) continue;
    const SimTK::MassProperties& mp = m.matter.getMobilizedBody(b).getDefaultMassProperties();
    jf.gravity_body.push_back(b);
    jf.gravity_mass.push_back(mp.getMass());
    jf.gravity_com_B.push_back(mp.getMassCenter());
  }
  SimTK::Force::Custom(m.forces, new JointForces(jf));

  // Force evaluation stays on this thread (no element asks for parallel evaluation).
  m.system.realizeTopology();
  m.scratch = m.system.getDefaultState();
  for (int i = 0; i < num_joints_; ++i) {
    jf.q_index.push_back(m.joint_mobod[static_cast<std::size_t>(i)].getFirstQIndex(m.scratch));
    jf.u_index.push_back(m.joint_mobod[static_cast<std::size_t>(i)].getFirstUIndex(m.scratch));
  }
  m.tau_u.resize(m.matter.getNU(m.scratch));
  m.tau_u = 0.0;
  const auto nq = static_cast<std::size_t>(m.matter.getNQ(m.scratch));
  const auto nu = static_cast<std::size_t>(m.matter.getNU(m.scratch));
  for (auto* v : {&m.q0, &m.qd1, &m.qd2, &m.qd3}) v->assign(nq, 0.0);
  for (auto* v : {&m.u0, &m.ud1, &m.ud2, &m.ud3}) v->assign(nu, 0.0);
  switch (config.integrator) {
    case IntegratorKind::kRungeKutta3:
      break;  // the plant's own (step() below)
    case IntegratorKind::kRungeKutta2:
      m.integrator = std::make_unique<SimTK::RungeKutta2Integrator>(m.system);
      break;
    case IntegratorKind::kSemiExplicitEuler2:
      m.integrator = std::make_unique<SimTK::SemiExplicitEuler2Integrator>(m.system);
      break;
    case IntegratorKind::kVerlet:
      m.integrator = std::make_unique<SimTK::VerletIntegrator>(m.system);
      break;
  }
  if (m.integrator) {
    m.integrator->setFixedStepSize(step_s_);
    m.integrator->setAllowInterpolation(false);
    m.integrator->setProjectEveryStep(false);
  }
  std::vector<double> zero(static_cast<std::size_t>(num_joints_), 0.0);
  for (int i = 0; i < num_joints_; ++i)
    zero[static_cast<std::size_t>(i)] =
        std::clamp(0.0, m.lower[static_cast<std::size_t>(i)], m.upper[static_cast<std::size_t>(i)]);
  reset(zero.data());
}

Plant::~Plant() = default;

double Plant::time_s() const {
  return impl_->current().getTime();
}

void Plant::reset(const double* q_rad) {
  Impl& m = *impl_;
  SimTK::State s = m.system.getDefaultState();
  for (int i = 0; i < num_joints_; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const double q = std::isfinite(q_rad[i]) ? std::clamp(q_rad[i], m.lower[k], m.upper[k])
                                             : std::clamp(0.0, m.lower[k], m.upper[k]);
    m.joint_mobod[k].setOneQ(s, SimTK::MobilizerQIndex(0), q);
    m.joint_mobod[k].setOneU(s, SimTK::MobilizerUIndex(0), 0.0);
  }
  s.setTime(0.0);
  if (m.integrator) {
    m.drive_torque.clearAllForces(s);
    m.integrator->initialize(s);
  } else {
    m.state = s;
    m.system.realizeModel(m.state);
    m.drive_torque.clearAllForces(m.state);
    m.system.realize(m.state, SimTK::Stage::Position);
  }
  steps_ = 0;
  m.clamped_last_step = false;
}

int Plant::step(const double* tau_Nm) {
  Impl& m = *impl_;
  SimTK::State& s = m.current();
  for (int i = 0; i < num_joints_; ++i)
    m.tau_u[m.joint_forces.u_index[static_cast<std::size_t>(i)]] =
        std::isfinite(tau_Nm[i]) ? tau_Nm[i] : 0.0;
  m.drive_torque.setAllMobilityForces(s, m.tau_u);
  ++steps_;
  // Exact multiples of the step: time never drifts from steps_ * h.
  const double t_end = static_cast<double>(steps_) * step_s_;
  if (m.integrator) {
    // New torques (and a clamp after the last step) are discontinuities the integrator must know
    // of. After (re)initialisation the first stepTo() only reports the start of a continuous
    // interval, hence the loop.
    m.integrator->reinitialize(
        m.clamped_last_step ? SimTK::Stage::Position : SimTK::Stage::Dynamics, false);
    for (int guard = 0; m.integrator->getAdvancedTime() < t_end && guard < 8; ++guard)
      m.integrator->stepTo(t_end);
    if (m.integrator->getAdvancedTime() < t_end)
      throw PlantError("plant: the integrator failed to reach t = " + std::to_string(t_end) + " s");
  } else {
    // Kutta's third-order rule, one fixed step h with the torque held (every step starts a new
    // continuous interval, so nothing carries over between steps and discontinuities are exact):
    //   k1 = f(t, y),  k2 = f(t + h/2, y + h/2 k1),  k3 = f(t + h, y - h k1 + 2h k2),
    //   y+ = y + h/6 (k1 + 4 k2 + k3).
    // Three realizations through Acceleration per step and nothing else: no error estimate, no
    // event handling, no Report stage (what SimTK::Integrator adds per step and we do not use).
    // The system is autonomous, so the stage times are not set (see derivatives()).
    const double h = step_s_;
    const std::size_t nq = m.q0.size(), nu = m.u0.size();
    {
      const SimTK::Vector& Q = m.matter.getQ(s);
      for (std::size_t i = 0; i < nq; ++i) m.q0[i] = Q[static_cast<int>(i)];
      const SimTK::Vector& U = m.matter.getU(s);
      for (std::size_t i = 0; i < nu; ++i) m.u0[i] = U[static_cast<int>(i)];
    }
    // (qd3, ud3) first hold the stage states y + h/2 k1 and y - h k1 + 2h k2, then k3:
    // derivatives() reads all of its q/u input before it writes qd/ud.
    m.derivatives(m.q0.data(), m.u0.data(), m.qd1.data(), m.ud1.data());
    for (std::size_t i = 0; i < nq; ++i) m.qd3[i] = m.q0[i] + 0.5 * h * m.qd1[i];
    for (std::size_t i = 0; i < nu; ++i) m.ud3[i] = m.u0[i] + 0.5 * h * m.ud1[i];
    m.derivatives(m.qd3.data(), m.ud3.data(), m.qd2.data(), m.ud2.data());
    for (std::size_t i = 0; i < nq; ++i) m.qd3[i] = m.q0[i] + h * (2.0 * m.qd2[i] - m.qd1[i]);
    for (std::size_t i = 0; i < nu; ++i) m.ud3[i] = m.u0[i] + h * (2.0 * m.ud2[i] - m.ud1[i]);
    m.derivatives(m.qd3.data(), m.ud3.data(), m.qd3.data(), m.ud3.data());
    s.setTime(t_end);
    SimTK::Vector& Q = m.matter.updQ(s);
    for (std::size_t i = 0; i < nq; ++i)
      Q[static_cast<int>(i)] = m.q0[i] + h / 6.0 * (m.qd1[i] + 4.0 * m.qd2[i] + m.qd3[i]);
    SimTK::Vector& U = m.matter.updU(s);
    for (std::size_t i = 0; i < nu; ++i)
      U[static_cast<int>(i)] = m.u0[i] + h / 6.0 * (m.ud1[i] + 4.0 * m.ud2[i] + m.ud3[i]);
  }
  // The rigid end stop: a link rests at its mechanical limit, never beyond. The penalty stop
  // above shapes the impact within the step; this clamp is an inelastic impact (velocity into the
  // stop removed) and guarantees the limit regardless of the stop's compliance.
  SimTK::State& after = m.current();
  int clamped = 0;
  for (int i = 0; i < num_joints_; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const int qi = m.joint_forces.q_index[k], ui = m.joint_forces.u_index[k];
    const double q = m.matter.getQ(after)[qi];
    if (q >= m.lower[k] && q <= m.upper[k]) continue;
    const double u = m.matter.getU(after)[ui];
    const bool low = q < m.lower[k];
    m.matter.updQ(after)[qi] = low ? m.lower[k] : m.upper[k];
    if (low ? u < 0.0 : u > 0.0) m.matter.updU(after)[ui] = 0.0;
    ++clamped;
  }
  m.clamped_last_step = clamped > 0;
  return clamped;
}

double Plant::position_rad(int joint) const {
  return impl_->matter.getQ(
      impl_->current())[impl_->joint_forces.q_index[static_cast<std::size_t>(joint)]];
}
double Plant::velocity_rad_s(int joint) const {
  return impl_->matter.getU(
      impl_->current())[impl_->joint_forces.u_index[static_cast<std::size_t>(joint)]];
}
void Plant::positions(double* q_rad) const {
  const SimTK::Vector& q = impl_->matter.getQ(impl_->current());
  for (int i = 0; i < num_joints_; ++i)
    q_rad[i] = q[impl_->joint_forces.q_index[static_cast<std::size_t>(i)]];
}
void Plant::velocities(double* u_rad_s) const {
  const SimTK::Vector& u = impl_->matter.getU(impl_->current());
  for (int i = 0; i < num_joints_; ++i)
    u_rad_s[i] = u[impl_->joint_forces.u_index[static_cast<std::size_t>(i)]];
}

Eigen::Isometry3d Plant::linkPose(std::string_view link) const {
  const auto it = impl_->link_body.find(link);
  if (it == impl_->link_body.end())
    throw PlantError("plant: no link named '" + std::string(link) + "'");
  const SimTK::State& s = impl_->current();
  impl_->system.realize(s, SimTK::Stage::Position);
  return toIsometry(impl_->matter.getMobilizedBody(it->second).getBodyTransform(s));
}

void Plant::massMatrixDiagonal(const double* q_rad, double* diagonal_kgm2) const {
  SimTK::State& s = impl_->scratch;
  for (int i = 0; i < num_joints_; ++i)
    impl_->joint_mobod[static_cast<std::size_t>(i)].setOneQ(s, SimTK::MobilizerQIndex(0), q_rad[i]);
  impl_->system.realize(s, SimTK::Stage::Position);
  SimTK::Matrix M;
  impl_->matter.calcM(s, M);
  for (int i = 0; i < num_joints_; ++i) {
    const int u = impl_->joint_mobod[static_cast<std::size_t>(i)].getFirstUIndex(s);
    diagonal_kgm2[i] = M(u, u);
  }
}

Eigen::Isometry3d Plant::linkPoseAt(const double* q_rad, std::string_view link) const {
  const auto it = impl_->link_body.find(link);
  if (it == impl_->link_body.end())
    throw PlantError("plant: no link named '" + std::string(link) + "'");
  SimTK::State& s = impl_->scratch;
  for (int i = 0; i < num_joints_; ++i)
    impl_->joint_mobod[static_cast<std::size_t>(i)].setOneQ(s, SimTK::MobilizerQIndex(0), q_rad[i]);
  impl_->system.realize(s, SimTK::Stage::Position);
  return toIsometry(impl_->matter.getMobilizedBody(it->second).getBodyTransform(s));
}

}  // namespace coverbal::sim
