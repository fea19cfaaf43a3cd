#pragma once
// The application's side of the meeting point: protocol structs <-> the control
// core's types (firmware/core/include/fuelpump/core/drive.hpp). It lives in the
// application because it knows both: the core never includes hal, and hal knows
// no control law. No OS, no heap, no libm.
//
//   SensorFrame  -> core::SensorInputs<T>     to_sensor_inputs()
//   core::DriveOutput<T> -> PwmCommand        to_pwm_command()
//   FuelCommand + DriveControl -> core::DriveCommand<T>, core::ControllerKind
//   core::DriveTelemetry<T> -> TelemetryFlow, TelemetryCurrents
//
// Bit identity with the in-process simulation (tools/sim, Drive<float>): the plant
// side rounds its doubles to float32 exactly as the simulation's static_cast<float>
// does, and the duties travel as the float32 bits the drive produced, so with
// T = float these conversions are exact (tests/hal/test_links.cpp checks the bits).
#include <cstdint>

#include "fuelpump/core/drive.hpp"
#include "fuelpump/protocol/messages.hpp"

namespace fuelpump::app {

inline constexpr double kM3sPerLpm = 1.0e-3 / 60.0;                  // 1 L/min in m3/s
inline constexpr double kRpmPerRadS = 60.0 / 6.28318530717958647692;  // 1 rad/s in rpm

static_assert(core::kPhases == protocol::kPhaseCount, "six phases, a1 b1 c1 a2 b2 c2, on both sides");
static_assert(static_cast<int>(core::ControllerKind::kPi) == static_cast<int>(protocol::Controller::kPi) &&
                  static_cast<int>(core::ControllerKind::kSmc) == static_cast<int>(protocol::Controller::kSmc) &&
                  static_cast<int>(core::ControllerKind::kPasmc) == static_cast<int>(protocol::Controller::kPasmc),
              "DriveControl.Controller values are the core's ControllerKind values");

constexpr core::ControllerKind to_controller_kind(protocol::Controller c) {
  return static_cast<core::ControllerKind>(static_cast<std::uint8_t>(c));
}
constexpr protocol::Controller to_protocol_controller(core::ControllerKind k) {
  return static_cast<protocol::Controller>(static_cast<std::uint8_t>(k));
}

template <typename T>
void to_sensor_inputs(const protocol::SensorFrame& f, core::SensorInputs<T>& in) {
  for (int i = 0; i < core::kPhases; ++i) in.i_phase_A[i] = static_cast<T>(f.i_phase_A[i]);
  in.theta_m_rad = static_cast<T>(f.theta_m_rad);
  in.vdc_V = static_cast<T>(f.vdc_V);
  in.flowmeter_m3_s = static_cast<T>(f.flowmeter_m3_s);
}

template <typename T>
protocol::PwmCommand to_pwm_command(const core::DriveOutput<T>& out, std::uint32_t frame_counter,
                                    std::uint32_t answered_sensor_counter) {
  protocol::PwmCommand p{};
  p.frame_counter = frame_counter;
  p.sensor_counter = answered_sensor_counter;
  for (int i = 0; i < core::kPhases; ++i) p.duty[i] = static_cast<float>(out.duty[i]);
  p.enable = out.enable;
  return p;
}

// The demanded flow at the horizon, in m3/s. enable comes from DriveControl (and the
// firmware's own safe-state logic: CommandReceiver::fuel_stale / control_stale).
template <typename T>
core::DriveCommand<T> to_drive_command(const protocol::FuelCommand& fc, bool enable) {
  return core::DriveCommand<T>{static_cast<T>(static_cast<double>(fc.flow_lpm) * kM3sPerLpm), enable};
}

template <typename T>
protocol::TelemetryFlow to_telemetry_flow(const core::DriveTelemetry<T>& tel, T flowmeter_m3_s) {
  protocol::TelemetryFlow t{};
  t.flowmeter_lpm = static_cast<float>(static_cast<double>(flowmeter_m3_s) / kM3sPerLpm);
  t.speed_rpm = static_cast<float>(static_cast<double>(tel.omega_rad_s) * kRpmPerRadS);
  t.shaped_flow_lpm = static_cast<float>(static_cast<double>(tel.shaped_flow_m3_s) / kM3sPerLpm);
  return t;
}

template <typename T>
protocol::TelemetryCurrents to_telemetry_currents(const core::DriveTelemetry<T>& tel) {
  protocol::TelemetryCurrents t{};
  t.id_A = static_cast<float>(tel.id_A);
  t.iq_A = static_cast<float>(tel.iq_A);
  t.ix_A = static_cast<float>(tel.ix_A);
  t.iy_A = static_cast<float>(tel.iy_A);
  return t;
}

}  // namespace fuelpump::app
