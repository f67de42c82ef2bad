// Couples the HAL's emulated CiA 402 drives (hal/cia402/emulated_robot.hpp: a VirtualBus per bus
// of the hardware file, a DriveEmulator per node in external-physics mode) to the rig's servos.
// The target side runs Cia402Drives on the emulated robot's master endpoints: exactly the code
// that drives real CAN, only the bus backend and the clock differ.
//
// Per control tick at time t, after the target's tick has cycled its masters at t:
//   drivesStep(t)     the emulated robot steps its drives at t (a SYNC applies the RPDO that
//                     arrived before it -- the one-SYNC latency of a synchronous RPDO -- and
//                     answers with TPDO1); the target applied at this SYNC goes to the joint's
//                     servo at once with command_latency_sync_periods 1 (the default), N - 1
//                     further SYNCs of the joint's bus later with N > 1 (a drive whose command
//                     path is slower); a drive not in "operation enabled" (booting, quick stop,
//                     fault) holds its joint as a braked axis does;
//   rig.advanceControlPeriod()
//   publishActuals()  each servo's encoder position -> the drive's position actual.
// Single-threaded and deterministic; no allocation.
#pragma once

#include <cstdint>
#include <vector>

#include "hal/cia402/emulated_robot.hpp"
#include "sim/rig/sim_rig.hpp"

namespace coverbal::sim {

class DriveCoupling {
 public:
  // Both must outlive the coupling; build the robot in FollowMode::kExternal (in kIdeal its
  // drives would report their targets instead of the plant). command_latency_sync_periods (the
  // sim config's field, >= 1): SYNC periods from the SYNC a target was sent before to the SYNC
  // at which it reaches the servo. Throws SimConfigError on a joint count mismatch or a latency
  // below 1 (a synchronous RPDO cannot apply before the next SYNC) or above 100.
  DriveCoupling(SimRig& rig, cia402::EmulatedRobot& robot, int command_latency_sync_periods = 1);

  // Holds every joint (drives not yet enabled) and publishes the encoders; call after
  // rig.reset() and before the first tick.
  void start();
  void drivesStep(std::int64_t now_ns);
  void publishActuals();
  // The drive of `joint` faults now (EMCY + fault state); its servo holds the joint.
  void injectFault(int joint, std::uint16_t emcy_error_code = 0x5530,
                   std::uint8_t error_register = 0x01);

 private:
  SimRig& rig_;
  cia402::EmulatedRobot& robot_;
  std::vector<std::uint64_t> last_sync_;
  std::vector<char> enabled_;
  // The extra delay: delay_ = latency - 1 SYNCs. Per joint a ring of the targets its drive
  // applied at its last delay_ SYNCs (rad; joint j's slots at j * delay_), the next slot to
  // overwrite (the oldest) and how many are filled since start().
  int delay_ = 0;
  std::vector<double> applied_;
  std::vector<int> head_;
  std::vector<int> filled_;
};

}  // namespace coverbal::sim
