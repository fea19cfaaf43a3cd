#pragma once
// A steady sensor stream for the control core alone (no plant, no bus): the
// machine turning at the 56 L/min operating point with the currents the load
// needs, as six phase currents, rotor angle, bus voltage and flowmeter.
// One mechanical revolution is tabulated before the loop (the speed is rounded
// so that a revolution is a whole number of periods, and the flow command is
// the flow whose Eq.(11)-(12) speed that is). Step n reads entry n % size:
// fuelpump-rtloop passes the count of executed steps, so a skipped period does
// not jump the angle and the drive always sees the same steady machine (its
// observer assumes one period between samples).
#include <cstddef>
#include <cstdint>
#include <vector>

#include "fuelpump/core/drive.hpp"

namespace fuelpump::rtloop {

inline constexpr double kRatedFlow_m3_s = 56.0 / 60'000.0;  // 56 L/min, the paper's Case 3 end point
inline constexpr double kBusVoltage_V = 270.0;              // README: 270 V bus

struct OperatingPoint {
  double flow_m3_s;                // the command
  double omega_rad_s;              // mechanical
  double id_A;                     // from the drive's field weakening at this point
  double iq_A;                     // carries the load torque
  double load_torque_Nm;           // displacement * (Po - Pi) + B omega, nominal models
  double vdc_V;
  std::size_t steps_per_revolution;
};

class SyntheticSensorStream {
 public:
  SyntheticSensorStream(const core::DriveConfig<float>& cfg, double target_flow_m3_s, double vdc_V);

  // Re-tabulate with this d current (the drive's own reference at the point).
  void set_id(double id_A);

  const core::SensorInputs<float>& at(std::uint64_t cycle) const { return table_[cycle % table_.size()]; }
  const OperatingPoint& point() const { return op_; }
  core::DriveCommand<float> command() const {
    return core::DriveCommand<float>{static_cast<float>(op_.flow_m3_s), true};
  }

 private:
  void tabulate();
  core::DriveConfig<float> cfg_;
  OperatingPoint op_{};
  std::vector<core::SensorInputs<float>> table_;
};

// Configure the drive (the given config, usually the defaults with a
// controller chosen), start it in steady state at the stream's point, take its
// field-weakening d current into the stream, and start it again.
void prepare_drive(core::Drive<float>& drive, const core::DriveConfig<float>& cfg, SyntheticSensorStream& stream);

const char* controller_name(core::ControllerKind k);
bool parse_controller(const char* s, core::ControllerKind& k);

}  // namespace fuelpump::rtloop
