#pragma once
// The whole application fast step as a PIL kernel: one record per PWM period,
// what a board does in it. First the command frames that arrived for this
// period go through FirmwareApp::on_command (E2E receiver included), then
// FirmwareApp::fast_step runs (sensor gate, command timeouts, Drive::step,
// overspeed and duty checks, telemetry every 200 steps into a counting Outbox).
// The controller is the one the trace's DriveControl frames select; the drive
// configuration is the checked-in default design, i.e. what fuelpump-sim runs.
#include <cstdint>

namespace fuelpump::pil::app {

// A classic CAN frame as it arrived (FuelCommand / DriveControl: 11-bit id, <= 8 bytes).
struct CommandFrame {
  std::uint32_t id;
  std::uint32_t len;
  std::uint8_t data[8];
};
static_assert(sizeof(CommandFrame) == 16, "record layout is part of the trace format");

inline constexpr std::uint32_t kMaxFramesPerPeriod = 2;  // DriveControl then FuelCommand

struct AppInput {
  float i_phase_A[6];
  float theta_m_rad;
  float vdc_V;
  float flowmeter_m3_s;
  std::uint32_t now_us;       // the board's clock (32 bits: 71 min of trace)
  std::uint32_t frame_count;  // frames[0..frame_count) in arrival order, before the sample
  CommandFrame frames[kMaxFramesPerPeriod];
};
static_assert(sizeof(AppInput) == 76, "record layout is part of the trace format");

inline constexpr std::uint32_t kFlagEnabled = 1U << 0;       // duties.enable
inline constexpr std::uint32_t kFlagCommandFrame = 1U << 1;  // this period carried a command frame
inline constexpr std::uint32_t kFlagSlowTick = 1U << 2;      // the drive ran its slow loop
inline constexpr std::uint32_t kFlagTelemetry = 1U << 3;     // telemetry was due (snapshot taken for the main loop)

// Python struct "<6f4I"; flags is field 9 (tests/pil/CMakeLists.txt, tools/pil-cost).
struct AppOutput {
  float duty[6];
  std::uint32_t state;        // protocol::DriveState
  std::uint32_t fault_flags;  // FaultFlag | FaultFlagWide
  std::uint32_t frames_sent;  // Outbox frames of this period
  std::uint32_t flags;
};
static_assert(sizeof(AppOutput) == 40, "record layout is part of the trace format");

}  // namespace fuelpump::pil::app
