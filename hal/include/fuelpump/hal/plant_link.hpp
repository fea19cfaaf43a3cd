#pragma once
// The plant emulator's side of the meeting point. hal/ does not include plant
// headers, so these are templates over any type with the plant's member names:
//   Sample:          t_s, i_phase_A[6], theta_m_rad, vdc_V, flowmeter_m3_s  (doubles)
//   InverterCommand: duty[6] (double), enable
// i.e. fuelpump::plant::SensorSample and fuelpump::plant::InverterCommand.
//
// Rounding: each double becomes float32 by static_cast<float>, as the in-process
// simulation does before Drive<float>::step, and the duties come back as the exact
// float32 the firmware computed, widened to double as the simulation does. So a
// lockstep HIL run sees bit for bit what the in-process simulation sees.
#include <cstddef>
#include <cstdint>

#include "fuelpump/protocol/messages.hpp"

namespace fuelpump::hal {

// Seconds -> nanoseconds, rounded (t <= 0 -> 0).
constexpr std::uint64_t ns_from_seconds(double t_s) {
  return t_s <= 0.0 ? 0U : static_cast<std::uint64_t>(t_s * 1e9 + 0.5);
}

template <typename Sample>
protocol::SensorFrame to_sensor_frame(const Sample& s, std::uint32_t frame_counter, std::uint64_t time_ns) {
  protocol::SensorFrame f{};
  f.frame_counter = frame_counter;
  f.time_ns = time_ns;
  for (std::size_t i = 0; i < static_cast<std::size_t>(protocol::kPhaseCount); ++i) {
    f.i_phase_A[i] = static_cast<float>(s.i_phase_A[i]);
  }
  f.theta_m_rad = static_cast<float>(s.theta_m_rad);
  f.vdc_V = static_cast<float>(s.vdc_V);
  f.flowmeter_m3_s = static_cast<float>(s.flowmeter_m3_s);
  return f;
}

// Time stamp from the sample's own t_s.
template <typename Sample>
protocol::SensorFrame to_sensor_frame(const Sample& s, std::uint32_t frame_counter) {
  return to_sensor_frame(s, frame_counter, ns_from_seconds(s.t_s));
}

template <typename InverterCommand>
void to_inverter_command(const protocol::PwmCommand& p, InverterCommand& out) {
  for (std::size_t i = 0; i < static_cast<std::size_t>(protocol::kPhaseCount); ++i) {
    out.duty[i] = static_cast<double>(p.duty[i]);
  }
  out.enable = p.enable;
}

}  // namespace fuelpump::hal
