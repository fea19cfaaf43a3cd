#pragma once
namespace fuelpump::targets::stm32g4 {

// What a driver's init reports (kept in main()'s BootReport for a debugger).
// kNotImplemented: the init was not attempted (an earlier step failed).
enum class DriverStatus {
  kNotImplemented,
  kReady,
  kFailed,
};

}  // namespace fuelpump::targets::stm32g4
