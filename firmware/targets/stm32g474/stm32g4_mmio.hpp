#pragma once
// Register access for the STM32G474 drivers (target only; the pure configuration code
// and the host tests use stm32g4_registers.hpp alone).
#include <cstdint>

#include "fuelpump/targets/cortex_m4.hpp"
#include "stm32g4_registers.hpp"

namespace fuelpump::targets::stm32g4 {

using cortex_m4::read_and_discard;
using cortex_m4::reg32;

inline void modify(std::uintptr_t address, std::uint32_t clear, std::uint32_t set) {
  reg32(address) = (reg32(address) & ~clear) | set;
}

// Polls until (register & mask) == value; false after `polls` reads.
inline bool wait_for(std::uintptr_t address, std::uint32_t mask, std::uint32_t value, std::uint32_t polls) {
  for (std::uint32_t poll = 0; poll < polls; ++poll) {
    if ((reg32(address) & mask) == value) {
      return true;
    }
  }
  return false;
}

// NVIC (ARMv7-M B3.4): priority in the upper kNvicPriorityBits of each IPR byte.
inline void nvic_set_priority(std::uint32_t irq_line, std::uint32_t priority) {
  auto* ipr = reinterpret_cast<volatile std::uint8_t*>(core::kNvicIpr0 + irq_line);
  *ipr = static_cast<std::uint8_t>((priority << (8u - core::kNvicPriorityBits)) & 0xFFu);
}
inline void nvic_enable(std::uint32_t irq_line) {
  reg32(core::kNvicIcpr0 + 4u * (irq_line / 32u)) = 1u << (irq_line % 32u);
  reg32(core::kNvicIser0 + 4u * (irq_line / 32u)) = 1u << (irq_line % 32u);
}
inline void nvic_disable(std::uint32_t irq_line) {
  reg32(core::kNvicIcer0 + 4u * (irq_line / 32u)) = 1u << (irq_line % 32u);
}
inline bool nvic_pending(std::uint32_t irq_line) {
  return (reg32(core::kNvicIspr0 + 4u * (irq_line / 32u)) & (1u << (irq_line % 32u))) != 0u;
}

inline void dsb() { __asm__ volatile("dsb" : : : "memory"); }

}  // namespace fuelpump::targets::stm32g4

namespace fuelpump::targets::stm32g4 {

// Cycle counter (ARMv7-M C1.8.8 DWT_CYCCNT; present on the STM32G474's Cortex-M4). Enabled
// once in main(); it keeps counting without a debugger attached.
inline void cycle_counter_enable() {
  reg32(core::kDemcr) = reg32(core::kDemcr) | core::kDemcrTrcena;
  reg32(core::kDwtCyccnt) = 0u;
  reg32(core::kDwtCtrl) = reg32(core::kDwtCtrl) | core::kDwtCtrlCyccntena;
}
inline std::uint32_t cycle_count() { return reg32(core::kDwtCyccnt); }
inline void delay_cycles(std::uint32_t cycles) {
  const std::uint32_t start = cycle_count();
  while (cycle_count() - start < cycles) {
  }
}

}  // namespace fuelpump::targets::stm32g4
