#include "stm32g4_iwdg.hpp"

#include "stm32g4_mmio.hpp"

namespace fuelpump::targets::stm32g4 {

DriverStatus iwdg_start() {
  // RM0440 "IWDG": start (the LSI turns on by itself), unlock PR/RLR/WINR, write them,
  // wait until the updates reached the LSI domain, then reload.
  reg32(iwdg::kKr) = iwdg::kKeyStart;
  reg32(iwdg::kKr) = iwdg::kKeyAccess;
  reg32(iwdg::kPr) = kIwdgConfig.pr;
  reg32(iwdg::kRlr) = kIwdgConfig.rlr;
  // PVU/RVU take a few LSI periods (about 5 x 31 us); 100 000 polls is far more.
  const bool updated = wait_for(iwdg::kSr, iwdg::kSrBusyMask, 0u, 100'000u);
  reg32(iwdg::kKr) = iwdg::kKeyReload;
  return updated ? DriverStatus::kReady : DriverStatus::kFailed;
}

void iwdg_refresh() { reg32(iwdg::kKr) = iwdg::kKeyReload; }

}  // namespace fuelpump::targets::stm32g4
