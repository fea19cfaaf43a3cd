#pragma once
// The engine controller's side of the command link: the demanded flow
// as the FuelCommand frame carries it (0.001 L/min steps), and back as the
// firmware sees it. fuelpump-engine sends exactly this, and fuelpump-sim
// passes its commands through the same rounding, so a lockstep HIL run and
// the in-process simulation see the same bits.
#include "fuelpump/hal/can_frame.hpp"
#include "fuelpump/app/protocol_link.hpp"
#include "fuelpump/protocol/codec.hpp"

namespace fuelpump::hil {

inline protocol::FuelCommand fuel_command_for(double flow_m3_s, double horizon_s) {
  protocol::FuelCommand c{};
  c.flow_lpm = static_cast<float>(flow_m3_s / app::kM3sPerLpm);
  c.horizon_ms = static_cast<float>(horizon_s * 1e3);
  return c;
}

// The FuelCommand frame for a demanded flow. false when the codec had to clamp
// a value into its DBC range (the flow outside [flow_min_lpm(), flow_max_lpm()],
// NaN, or the horizon outside its range): such a frame must not be sent, since
// the firmware would run a demand nobody asked for.
inline bool encode_fuel_command(double flow_m3_s, double horizon_s, std::uint8_t alive_counter, hal::CanFrame& out) {
  return protocol::encode(fuel_command_for(flow_m3_s, horizon_s), alive_counter, out);
}
inline double flow_min_lpm() { return protocol::kFuelCommandSignals[protocol::sig::kFuelFlowDemand].min; }
inline double flow_max_lpm() { return protocol::kFuelCommandSignals[protocol::sig::kFuelFlowDemand].max; }

// What the firmware gets for a demanded flow: encoded, decoded, converted.
inline float flow_seen_by_firmware_m3_s(double flow_m3_s, double horizon_s) {
  hal::CanFrame f{};
  protocol::encode(fuel_command_for(flow_m3_s, horizon_s), 0, f);
  protocol::FuelCommand back{};
  protocol::unpack(f, back);
  return app::to_drive_command<float>(back, true).flow_at_horizon_m3_s;
}

}  // namespace fuelpump::hil
