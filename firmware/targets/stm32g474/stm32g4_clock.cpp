#include "stm32g4_clock.hpp"

#include "stm32g4_mmio.hpp"

namespace fuelpump::targets::stm32g4 {
namespace {

// Generous bound on ready-flag polls (HSI16 and PLL lock take microseconds).
constexpr std::uint32_t kReadyPolls = 100'000u;

bool wait_until_set(std::uintptr_t address, std::uint32_t mask) {
  return wait_for(address, mask, mask, kReadyPolls);
}

bool wait_until_clear(std::uintptr_t address, std::uint32_t mask) {
  return wait_for(address, mask, 0u, kReadyPolls);
}

}  // namespace

bool configure_system_clock_170MHz() {
  // 1. PWR registers need their bus clock; the read back makes sure the enable took
  //    effect before the first PWR access.
  modify(rcc::kApb1Enr1, 0u, rcc::kApb1Enr1PwrEn);
  cortex_m4::read_and_discard(rcc::kApb1Enr1);

  // 2. Vcore range 1 (the reset value), then range 1 boost, still at 16 MHz.
  modify(pwr::kCr1, pwr::kCr1VosMask, pwr::kCr1VosRange1);
  if (!wait_until_clear(pwr::kSr2, pwr::kSr2Vosf)) {
    return false;
  }
  modify(pwr::kCr5, pwr::kCr5R1Mode, 0u);

  // 3. Flash wait states for the target frequency before the frequency rises
  //    (more wait states than needed are always safe), with prefetch and caches.
  modify(flash::kAcr, flash::kAcrLatencyMask,
         kFlashWaitStates | flash::kAcrPrftEn | flash::kAcrIcEn | flash::kAcrDcEn);
  if ((reg32(flash::kAcr) & flash::kAcrLatencyMask) != kFlashWaitStates) {
    return false;
  }

  // 4. HSI16 on (it is after reset), PLL off while it is configured (it is after reset).
  modify(rcc::kCr, 0u, rcc::kCrHsiOn);
  if (!wait_until_set(rcc::kCr, rcc::kCrHsiRdy)) {
    return false;
  }
  modify(rcc::kCr, rcc::kCrPllOn, 0u);
  if (!wait_until_clear(rcc::kCr, rcc::kCrPllRdy)) {
    return false;
  }

  // 5. PLL: HSI16 / M=4 * N=85 / R=2 = 170 MHz on PLLR; P and Q outputs off.
  reg32(rcc::kPllCfgr) = rcc::kPllCfgrSrcHsi16 | ((kPllM - 1u) << rcc::kPllCfgrMShift) |
                         (kPllN << rcc::kPllCfgrNShift) |
                         (((kPllR / 2u) - 1u) << rcc::kPllCfgrRShift) | rcc::kPllCfgrREn;
  modify(rcc::kCr, 0u, rcc::kCrPllOn);
  if (!wait_until_set(rcc::kCr, rcc::kCrPllRdy)) {
    return false;
  }

  // 6. Switch SYSCLK to the PLL with the AHB prescaler at /2 (85 MHz HCLK), as RM0440
  //    requires for a switch to more than 80 MHz; APB1 and APB2 at /1.
  modify(rcc::kCfgr, rcc::kCfgrHpreMask | rcc::kCfgrPpre1Mask | rcc::kCfgrPpre2Mask,
         rcc::kCfgrHpreDiv2);
  modify(rcc::kCfgr, rcc::kCfgrSwMask, rcc::kCfgrSwPll);
  for (std::uint32_t poll = 0; (reg32(rcc::kCfgr) & rcc::kCfgrSwsMask) != rcc::kCfgrSwsPll;
       ++poll) {
    if (poll == kReadyPolls) {
      return false;
    }
  }

  // 7. At least 1 us at the intermediate frequency, then HCLK = SYSCLK = 170 MHz.
  //    200 polls of a volatile register take well over 200 AHB cycles at 85 MHz.
  for (std::uint32_t poll = 0; poll < 200u; ++poll) {
    cortex_m4::read_and_discard(rcc::kCfgr);
  }
  modify(rcc::kCfgr, rcc::kCfgrHpreMask, rcc::kCfgrHpreDiv1);
  return true;
}

}  // namespace fuelpump::targets::stm32g4
