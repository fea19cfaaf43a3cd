#include "stm32g4_pwm.hpp"

#include "stm32g4_mmio.hpp"

namespace fuelpump::targets::stm32g4 {
namespace {

constexpr std::uint32_t kStartPolls = 100'000u;  // > 2 PWM periods of register reads

void write_timer(std::uintptr_t base, const AdvancedTimerRegisters& r) {
  reg32(base + tim::kCr1) = 0u;  // counter stopped while configured
  reg32(base + tim::kDier) = 0u;
  // BDTR first and in one write: LOCK (level 1) freezes most of it after this access.
  reg32(base + tim::kBdtr) = r.bdtr;
  reg32(base + tim::kAf1) = r.af1;
  reg32(base + tim::kPsc) = r.psc;
  reg32(base + tim::kArr) = r.arr;
  reg32(base + tim::kRcr) = r.rcr;
  reg32(base + tim::kCcr1) = r.ccr_initial;
  reg32(base + tim::kCcr2) = r.ccr_initial;
  reg32(base + tim::kCcr3) = r.ccr_initial;
  reg32(base + tim::kCcr4) = r.ccr4;
  reg32(base + tim::kCcmr1) = r.ccmr1;
  reg32(base + tim::kCcmr2) = r.ccmr2;
  reg32(base + tim::kCr2) = r.cr2;
  reg32(base + tim::kSmcr) = r.smcr;
  reg32(base + tim::kCcer) = r.ccer;
  reg32(base + tim::kCr1) = r.cr1;
  // UG: PSC, ARR, RCR (repetition counter = 1) and the CCR preloads take effect, CNT = 0.
  // With URS = 1 this sets no UIF.
  reg32(base + tim::kEgr) = tim::kEgrUg;
  reg32(base + tim::kSr) = 0u;
  reg32(base + tim::kDier) = r.dier;
}

}  // namespace

DriverStatus pwm_init() {
  modify(rcc::kApb2Enr, 0u, rcc::kApb2EnrTim1En | rcc::kApb2EnrTim8En);
  read_and_discard(rcc::kApb2Enr);
  write_timer(tim::kTim8Base, kPwmConfig.tim8);  // the slave first: armed before the master starts
  write_timer(tim::kTim1Base, kPwmConfig.tim1);
  const bool ok = reg32(tim::kTim1Base + tim::kArr) == kPwmConfig.tim1.arr &&
                  (reg32(tim::kTim1Base + tim::kBdtr) & tim::kBdtrMoe) == 0u;
  return ok ? DriverStatus::kReady : DriverStatus::kFailed;
}

DriverStatus pwm_start() {
  reg32(tim::kTim1Base + tim::kSr) = 0u;
  reg32(tim::kTim8Base + tim::kSr) = 0u;
  modify(tim::kTim1Base + tim::kCr1, 0u, tim::kCr1Cen);  // TRGO (MMS = enable) starts TIM8
  if (!wait_for(tim::kTim1Base + tim::kSr, tim::kSrUif, tim::kSrUif, kStartPolls)) {
    return DriverStatus::kFailed;
  }
  // Right after an underflow the centre-aligned counter counts up (DIR = 0); after an
  // overflow it counts down. RCR = 1 loaded by UG before the start must give the former.
  const bool counting_up = (reg32(tim::kTim1Base + tim::kCr1) & tim::kCr1Dir) == 0u;
  const bool tim8_running = (reg32(tim::kTim8Base + tim::kCr1) & tim::kCr1Cen) != 0u;
  reg32(tim::kTim1Base + tim::kSr) = ~tim::kSrUif;
  return counting_up && tim8_running ? DriverStatus::kReady : DriverStatus::kFailed;
}

void pwm_force_outputs_off() {
  modify(tim::kTim1Base + tim::kBdtr, tim::kBdtrMoe, 0u);
  modify(tim::kTim8Base + tim::kBdtr, tim::kBdtrMoe, 0u);
}

}  // namespace fuelpump::targets::stm32g4
