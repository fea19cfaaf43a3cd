#pragma once
namespace fuelpump::targets::stm32g4 {

// What a driver's init reports. Every driver of this skeleton is a stub that returns
// kNotImplemented and leaves its peripheral exactly as reset left it.
enum class DriverStatus {
  kNotImplemented,
  kReady,
  kFailed,
};

}  // namespace fuelpump::targets::stm32g4
