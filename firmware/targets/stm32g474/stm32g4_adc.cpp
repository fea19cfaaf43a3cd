#include "stm32g4_adc.hpp"

#include "stm32g4_clock.hpp"
#include "stm32g4_mmio.hpp"

namespace fuelpump::targets::stm32g4 {
namespace {

constexpr std::uint32_t kPolls = 100'000u;
// tADCVREG_STUP is 20 us at most (datasheet DS12288); 25 us at 170 MHz.
constexpr std::uint32_t kRegulatorStartupCycles = 25u * (kSysClock_Hz / 1'000'000u);
// After ADCAL falls, ADEN may be set only 4 ADC clock cycles later (RM0440
// "Calibration"); 16 HCLK = 4 ADC cycles at HCLK/4, 64 for margin.
constexpr std::uint32_t kAfterCalibrationCycles = 64u;

bool bring_up(std::uintptr_t base, const AdcRegisters& r) {
  reg32(base + adc::kCr) = 0u;                   // DEEPPWD = 0 (reset value 1)
  reg32(base + adc::kCr) = adc::kCrAdvregen;     // regulator on
  delay_cycles(kRegulatorStartupCycles);
  reg32(base + adc::kDifsel) = 0u;               // all single ended (written with ADEN = 0)
  reg32(base + adc::kCr) = adc::kCrAdvregen | adc::kCrAdcal;  // ADCALDIF = 0: single-ended calibration
  if (!wait_for(base + adc::kCr, adc::kCrAdcal, 0u, kPolls)) return false;
  delay_cycles(kAfterCalibrationCycles);
  reg32(base + adc::kIsr) = adc::kIsrAdrdy;
  reg32(base + adc::kCr) = adc::kCrAdvregen | adc::kCrAden;
  if (!wait_for(base + adc::kIsr, adc::kIsrAdrdy, adc::kIsrAdrdy, kPolls)) return false;
  reg32(base + adc::kIsr) = adc::kIsrAdrdy;
  reg32(base + adc::kCfgr) = r.cfgr;
  reg32(base + adc::kSmpr1) = r.smpr1;
  reg32(base + adc::kSmpr2) = r.smpr2;
  reg32(base + adc::kJsqr) = r.jsqr;
  reg32(base + adc::kIsr) = 0x7FFu;              // clear every flag (rc_w1)
  reg32(base + adc::kIer) = r.ier;
  // ADC_CR bits other than ADVREGEN/DEEPPWD/ADCALDIF are set-only (rs): writing 0 to
  // ADEN leaves it set, so only JADSTART is raised here (as ST's LL driver does).
  reg32(base + adc::kCr) = adc::kCrAdvregen | adc::kCrJadstart;  // wait for triggers
  return reg32(base + adc::kJsqr) == r.jsqr;
}

}  // namespace

DriverStatus adc_injected_init() {
  modify(rcc::kAhb2Enr, 0u, rcc::kAhb2EnrAdc12En);
  read_and_discard(rcc::kAhb2Enr);
  // CKMODE and DUAL are written while both ADCs are disabled (RM0440 "ADC12_CCR").
  reg32(adc::kCommon12Base + adc::kCommonCcr) = kAdcConfig.common_ccr;
  const bool ok1 = bring_up(adc::kAdc1Base, kAdcConfig.adc1);
  const bool ok2 = bring_up(adc::kAdc2Base, kAdcConfig.adc2);
  return ok1 && ok2 ? DriverStatus::kReady : DriverStatus::kFailed;
}

}  // namespace fuelpump::targets::stm32g4
