#pragma once
// Command path from the bus to the fast loop.
//
//   FDCAN1 interrupt -> RxRing (raw frames, stm32g4_fdcan.hpp)
//   main loop        -> on_command_frame(frame)      <- HOOK, NOT WIRED
//   on_command_frame -> command_publish(request)     (the decoder's job, not done)
//   fast loop        -> command_snapshot()           (stm32g4_control.cpp)
//
// on_command_frame() does nothing but count: the command decoding with the E2E CRC and
// alive counter (FuelCommand 0x200, DriveControl 0x201) is being written in
// hal/protocol. Until it calls command_publish(), no valid command ever exists, so the
// drive never leaves the safe state (PWM off). That is intended.
#include <cstdint>

#include "fuelpump/hal/can_frame.hpp"

namespace fuelpump::targets::stm32g4 {

using Frame = fuelpump::hal::CanFrame;

// HOOK for hal/protocol: called by the main loop for every received frame, in order.
void on_command_frame(const Frame& frame);

struct CommandFrameCounts {
  std::uint32_t fuel_command;   // id 0x200
  std::uint32_t drive_control;  // id 0x201
  std::uint32_t other;          // cannot happen with the hardware filters; counted anyway
};
CommandFrameCounts command_frame_counts();

// What the fast loop reads each period. `updates` increments with every publish; the
// fast loop measures the command's age from it (stale commands stop the drive).
struct DriveRequest {
  bool valid;
  bool enable;
  float flow_at_horizon_m3_s;
  std::uint32_t updates;
};

// For the decoder (main-loop context): publish a decoded, checked command.
void command_publish(bool enable, float flow_at_horizon_m3_s);
// Fast loop: a consistent copy (the publisher masks interrupts while it writes).
DriveRequest command_snapshot();

}  // namespace fuelpump::targets::stm32g4
