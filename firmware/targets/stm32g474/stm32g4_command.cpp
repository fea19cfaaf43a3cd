#include "stm32g4_command.hpp"

#include "fuelpump/targets/cortex_m4.hpp"

namespace fuelpump::targets::stm32g4 {
namespace {

CommandFrameCounts g_counts{};
DriveRequest g_request{false, false, 0.0f, 0u};  // written with interrupts masked

}  // namespace

void on_command_frame(const Frame& frame) {
  // Not wired: hal/protocol's decoder goes here (decode, E2E check, then command_publish).
  if (frame.id == 0x200u) {
    ++g_counts.fuel_command;
  } else if (frame.id == 0x201u) {
    ++g_counts.drive_control;
  } else {
    ++g_counts.other;
  }
}

CommandFrameCounts command_frame_counts() { return g_counts; }

void command_publish(bool enable, float flow_at_horizon_m3_s) {
  const std::uint32_t primask = cortex_m4::irq_save_and_disable();
  g_request.valid = true;
  g_request.enable = enable;
  g_request.flow_at_horizon_m3_s = flow_at_horizon_m3_s;
  g_request.updates = g_request.updates + 1u;
  cortex_m4::irq_restore(primask);
}

DriveRequest command_snapshot() {
  // Called from the highest-priority interrupt: the main loop cannot run in between.
  __asm__ volatile("" : : : "memory");
  return g_request;
}

}  // namespace fuelpump::targets::stm32g4
