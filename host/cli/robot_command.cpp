// `coverbal robot`: loads the robot description and prints what the controller will use.
#include <cmath>
#include <cstdio>
#include <exception>
#include <string>

#include "host/cli/commands.hpp"
#include "shared/config/hardware_config.hpp"
#include "shared/model/kinematics.hpp"

namespace coverbal::cli {

namespace {
template <int N>
void printChain(const model::KinematicChain<N>& c, const std::vector<double>& rest) {
  model::ChainData<N> d;
  model::JointVector<N> q;
  for (int i = 0; i < N; ++i) q[i] = rest[static_cast<std::size_t>(c.joint_index[i])];
  model::forwardKinematics(c, q, d);
  const auto p = d.X_WT.translation();
  std::printf("%s: %s -> %s, %d joints; tip at rest (%.3f, %.3f, %.3f) m in %s\n", c.name.c_str(),
              c.base_link.c_str(), c.tip_link.c_str(), N, p.x(), p.y(), p.z(), c.base_link.c_str());
  for (int i = 0; i < N; ++i) {
    const auto& l = c.limits[i];
    std::printf(
        "  %-18s axis (%+.2f %+.2f %+.2f)  [%+.2f, %+.2f] rad  %.1f rad/s  %.1f rad/s^2  %.0f N "
        "m\n",
        c.joint_names[i].c_str(), c.axis_J[i].x(), c.axis_J[i].y(), c.axis_J[i].z(), l.lower_rad,
        l.upper_rad, l.velocity_rad_s, l.acceleration_rad_s2, l.effort_Nm);
  }
}
}  // namespace

int runRobot(const std::vector<std::string>& args) {
  std::string urdf = config::referenceUrdfPath();
  std::string hardware = config::referenceHardwarePath();
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--help") {
      std::printf(
          "usage: coverbal robot [--urdf FILE] [--hardware FILE]\n"
          "Loads the robot description (default: the reference body in shared/robots/) and prints\n"
          "its chains, joint limits, hands, capsules and CAN layout.\n");
      return 0;
    } else if (args[i] == "--urdf" && i + 1 < args.size()) {
      urdf = args[++i];
    } else if (args[i] == "--hardware" && i + 1 < args.size()) {
      hardware = args[++i];
    } else {
      std::fprintf(stderr, "coverbal robot: unknown or incomplete option '%s'\n", args[i].c_str());
      return 2;
    }
  }
  try {
    const config::HardwareConfig hw = config::loadHardwareConfig(hardware);
    const model::RobotModel m = config::loadRobot(urdf, hw);
    for (const auto& w : m.warnings()) std::fprintf(stderr, "%s\n", w.c_str());
    const auto rest = config::restPose(m, hw);
    std::printf("robot '%s' from %s (%d actuated joints, base link '%s')\n", m.name().c_str(),
                urdf.c_str(), m.numJoints(), m.baseLink().c_str());
    printChain(m.arm(model::Side::kLeft), rest);
    printChain(m.arm(model::Side::kRight), rest);
    printChain(m.head(), rest);
    for (auto s : {model::Side::kLeft, model::Side::kRight}) {
      const auto& j = m.joints()[static_cast<std::size_t>(m.handJoint(s))];
      std::printf("hand: %-18s [%+.2f, %+.2f] rad (open %.2f, pointing %.2f, closed %.2f)\n",
                  j.name.c_str(), j.limits.lower_rad, j.limits.upper_rad, hw.hand_presets.open_rad,
                  hw.hand_presets.pointing_rad, hw.hand_presets.closed_rad);
    }
    std::printf("arm reach: left %.3f m, right %.3f m\n", m.armReach(model::Side::kLeft),
                m.armReach(model::Side::kRight));
    std::printf("capsules:");
    for (const auto& c : m.capsules()) std::printf(" %s(r=%.3f)", c.link.c_str(), c.radius_m);
    std::printf("\nCAN (%s, control loop %.0f Hz):\n", hardware.c_str(), hw.control_rate_hz);
    for (const auto& b : hw.buses) {
      std::printf("  %s: %d bit/s, SYNC %.0f Hz:", b.name.c_str(), b.bitrate_bit_s, b.sync_rate_hz);
      for (const auto& n : b.nodes) std::printf(" %d=%s", n.node_id, n.joint.c_str());
      std::printf("\n");
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
}

}  // namespace coverbal::cli
