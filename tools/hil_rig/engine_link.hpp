#pragma once
// The engine controller's side of the command link: the demanded flow
// as the FuelCommand frame carries it (0.001 L/min steps), and back as the
// firmware sees it. fuelpump-engine sends exactly this, and fuelpump-sim
// passes its commands through the same rounding, so a lockstep HIL run and
// the in-process simulation see the same bits.
#include "fuelpump/hal/can_frame.hpp"
#include "fuelpump/app/protocol_link.hpp"
#include "fuelpump/protocol/codec.hpp"
#include "fuelpump/protocol/e2e.hpp"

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

// The engine controller's two commands, each frame with the next alive counter of its
// own sequence (E2E: the firmware rejects a repeated or skipped counter). The counter
// moves only when a frame was made, so a frame that is not sent leaves no gap.
// fuelpump-engine sends through one; tests that play the engine controller too.
class EngineCommands {
 public:
  // The FuelCommand for a demanded flow; false (counter kept) when the codec would
  // clamp it (encode_fuel_command).
  bool fuel(double flow_m3_s, double horizon_s, hal::CanFrame& out) {
    if (!encode_fuel_command(flow_m3_s, horizon_s, fuel_counter_, out)) return false;
    fuel_counter_ = protocol::next_alive_counter(fuel_counter_);
    return true;
  }
  // DriveControl; false (counter kept) when it does not encode.
  bool control(const protocol::DriveControl& c, hal::CanFrame& out) {
    if (!protocol::encode(c, control_counter_, out)) return false;
    control_counter_ = protocol::next_alive_counter(control_counter_);
    return true;
  }
  // Tests: the FuelCommand of lpm L/min at a 2 ms horizon, and a PASMC DriveControl.
  hal::CanFrame fuel_lpm(double lpm, double horizon_s = 2e-3) {
    hal::CanFrame f{};
    (void)fuel(lpm * app::kM3sPerLpm, horizon_s, f);
    return f;
  }
  hal::CanFrame control(bool enable, bool lockstep = false, bool fault_reset = false,
                        protocol::Controller controller = protocol::Controller::kPasmc) {
    protocol::DriveControl d{};
    d.enable = enable;
    d.controller = controller;
    d.lockstep = lockstep;
    d.fault_reset = fault_reset;
    hal::CanFrame f{};
    (void)control(d, f);
    return f;
  }

 private:
  std::uint8_t fuel_counter_ = 0;
  std::uint8_t control_counter_ = 0;
};

}  // namespace fuelpump::hil
