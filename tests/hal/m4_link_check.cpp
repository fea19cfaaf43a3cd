// Compiled for the Cortex-M4F by tests/hal/m4_protocol_check.sh (not linked): the
// portable HAL headers and the firmware link instantiated as the firmware will.
#include "fuelpump/hal/bus.hpp"
#include "fuelpump/app/protocol_link.hpp"
#include "fuelpump/protocol/protocol.hpp"

namespace fh = fuelpump::hal;
namespace fa = fuelpump::app;
namespace fp = fuelpump::protocol;

// One PWM period of a HIL firmware loop, less the bus.
extern "C" bool fp_m4_period(const fh::CanFrame* sensor, fh::CanFrame* pwm,
                             fuelpump::core::Drive<float>* drive, std::uint32_t counter) {
  fp::SensorFrame s{};
  if (fp::decode(*sensor, s) != fp::RxStatus::kOk) return false;
  fuelpump::core::SensorInputs<float> in{};
  fa::to_sensor_inputs(s, in);
  fuelpump::core::DriveOutput<float> out{};
  drive->step(in, fuelpump::core::DriveCommand<float>{0.0F, true}, out);
  fp::encode(fa::to_pwm_command(out, counter, s.frame_counter), *pwm);
  return true;
}

extern "C" int fp_m4_command(fp::CommandReceiver* rx, const fh::CanFrame* f, std::uint64_t now_us,
                             fuelpump::core::DriveCommand<float>* cmd) {
  const fp::CommandRx r = rx->process(*f, now_us);
  if (r.ok() && r.kind == fp::CommandKind::kFuel) *cmd = fa::to_drive_command<float>(r.fuel, cmd->enable);
  if (rx->fuel_stale(now_us)) cmd->enable = false;
  return static_cast<int>(r.status);
}

extern "C" void fp_m4_telemetry(const fuelpump::core::DriveTelemetry<float>* t, fh::CanFrame* out3) {
  fp::encode(fa::to_telemetry_flow(*t, 0.0F), out3[0]);
  fp::encode(fa::to_telemetry_currents(*t), out3[1]);
  fp::TelemetryStatus s{};
  fp::encode(s, out3[2]);
}
