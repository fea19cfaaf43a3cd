#include "stm32g4_encoder.hpp"

#include "stm32g4_mmio.hpp"

namespace fuelpump::targets::stm32g4 {
DriverStatus encoder_init() {
  constexpr std::uintptr_t b = tim::kTim4Base;
  modify(rcc::kApb1Enr1, 0u, rcc::kApb1Enr1Tim4En);
  read_and_discard(rcc::kApb1Enr1);
  reg32(b + tim::kCr1) = 0u;
  reg32(b + tim::kTisel) = 0u;           // TI1 = CH1 pin, TI2 = CH2 pin
  reg32(b + tim::kAf1) = 0u;             // ETRSEL = 0000: ETR from its pin
  reg32(b + tim::kCcmr1) = kEncoderConfig.ccmr1;
  reg32(b + tim::kCcer) = kEncoderConfig.ccer;
  reg32(b + tim::kSmcr) = kEncoderConfig.smcr;
  reg32(b + tim::kEcr) = kEncoderConfig.ecr;
  reg32(b + tim::kPsc) = 0u;
  reg32(b + tim::kArr) = kEncoderConfig.arr;
  reg32(b + tim::kEgr) = tim::kEgrUg;
  reg32(b + tim::kCnt) = 0u;
  reg32(b + tim::kSr) = 0u;
  reg32(b + tim::kCr1) = kEncoderConfig.cr1;
  return reg32(b + tim::kArr) == kEncoderConfig.arr ? DriverStatus::kReady : DriverStatus::kFailed;
}

}  // namespace fuelpump::targets::stm32g4
