#pragma once
// Cortex-M4 core registers we use (ARMv7-M Architecture Reference Manual, B3.2 System
// Control Space). Core-only: identical on the STM32G474 and on QEMU's mps2-an386.
// (CPACR, 0xE000ED88, is set in assembly by cortex_m4_startup.c before any C code.)
#include <cstdint>

namespace fuelpump::targets::cortex_m4 {

inline volatile std::uint32_t& reg32(std::uintptr_t address) {
  return *reinterpret_cast<volatile std::uint32_t*>(address);
}

// A read whose value is not needed (read back after a write). `(void)reg32(a)` would not
// read at all: a discarded volatile lvalue is not accessed in C++.
inline void read_and_discard(std::uintptr_t address) {
  const std::uint32_t value = reg32(address);
  (void)value;
}

// System Control Block.
inline constexpr std::uintptr_t kScbIcsr = 0xE000ED04u;   // interrupt control and state
inline constexpr std::uintptr_t kScbAircr = 0xE000ED0Cu;  // application interrupt/reset control
inline constexpr std::uintptr_t kScbCfsr = 0xE000ED28u;   // configurable fault status
inline constexpr std::uintptr_t kScbHfsr = 0xE000ED2Cu;   // hard fault status

inline constexpr std::uint32_t kIcsrPendStSet = 1u << 26;  // SysTick exception pending
inline constexpr std::uint32_t kAircrVectKey = 0x05FAu << 16;
inline constexpr std::uint32_t kAircrSysResetReq = 1u << 2;

// SysTick (ARMv7-M B3.3).
inline constexpr std::uintptr_t kSysTickCsr = 0xE000E010u;
inline constexpr std::uintptr_t kSysTickRvr = 0xE000E014u;
inline constexpr std::uintptr_t kSysTickCvr = 0xE000E018u;
inline constexpr std::uint32_t kSysTickCsrEnable = 1u << 0;
inline constexpr std::uint32_t kSysTickCsrTickInt = 1u << 1;
inline constexpr std::uint32_t kSysTickCsrClkSourceCpu = 1u << 2;
inline constexpr std::uint32_t kSysTickMaxReload = 0x00FFFFFFu;  // 24-bit counter

// PRIMASK: mask every configurable-priority exception (SysTick included).
inline std::uint32_t irq_save_and_disable() {
  std::uint32_t primask = 0;
  __asm__ volatile("mrs %0, primask\n\tcpsid i" : "=r"(primask) : : "memory");
  return primask;
}

inline void irq_restore(std::uint32_t primask) {
  __asm__ volatile("msr primask, %0" : : "r"(primask) : "memory");
}

inline void irq_enable() { __asm__ volatile("cpsie i" : : : "memory"); }

}  // namespace fuelpump::targets::cortex_m4
