#include "stm32g4_fdcan.hpp"

#include "stm32g4_mmio.hpp"

namespace fuelpump::targets::stm32g4 {
namespace {

constexpr std::uintptr_t kBase = fdcan::kFdcan1Base;
constexpr std::uintptr_t kRam = fdcan::kSramBase;  // FDCAN1 owns the first 0x350 bytes
constexpr std::uint32_t kPolls = 100'000u;

volatile FdcanCounters g_counters{};

}  // namespace

DriverStatus fdcan_init() {
  modify(rcc::kCcipr, rcc::kCciprFdcanSelMask, rcc::kCciprFdcanSelPclk1);
  modify(rcc::kApb1Enr1, 0u, rcc::kApb1Enr1FdcanEn);
  read_and_discard(rcc::kApb1Enr1);

  // RM0440 "FDCAN": leave sleep (CSR = 0, wait CSA = 0), enter initialisation (INIT,
  // wait until it reads back), unlock the configuration (CCE).
  modify(kBase + fdcan::kCccr, fdcan::kCccrCsr, 0u);
  if (!wait_for(kBase + fdcan::kCccr, fdcan::kCccrCsa, 0u, kPolls)) return DriverStatus::kFailed;
  modify(kBase + fdcan::kCccr, 0u, fdcan::kCccrInit);
  if (!wait_for(kBase + fdcan::kCccr, fdcan::kCccrInit, fdcan::kCccrInit, kPolls)) return DriverStatus::kFailed;
  modify(kBase + fdcan::kCccr, 0u, fdcan::kCccrCce);

  reg32(fdcan::kCkdiv) = 0u;  // PDIV = 0000: kernel clock / 1 (written with INIT = CCE = 1)
  reg32(kBase + fdcan::kCccr) = kFdcanConfig.cccr;
  reg32(kBase + fdcan::kNbtp) = kFdcanConfig.nbtp;
  reg32(kBase + fdcan::kDbtp) = kFdcanConfig.dbtp;
  reg32(kBase + fdcan::kTdcr) = kFdcanConfig.tdcr;

  // Message RAM: cleared (it is not initialised by reset), then the filter list.
  for (std::uintptr_t offset = 0; offset < fdcan::kRamInstanceBytes; offset += 4u) {
    reg32(kRam + offset) = 0u;
  }
  for (std::uint32_t i = 0; i < kStandardFilterCountUsed; ++i) {
    reg32(kRam + fdcan::kRamStandardFilters + 4u * i) = kStandardFilters[i];
  }
  reg32(kBase + fdcan::kRxgfc) = kFdcanConfig.rxgfc;
  reg32(kBase + fdcan::kTxbc) = 0u;  // TFQM = 0: Tx FIFO mode (telemetry, in order)

  reg32(kBase + fdcan::kIr) = 0x00FFFFFFu;  // clear every flag (rc_w1)
  reg32(kBase + fdcan::kIls) = kFdcanConfig.ils;
  reg32(kBase + fdcan::kIe) = kFdcanConfig.ie;
  reg32(kBase + fdcan::kIle) = kFdcanConfig.ile;

  const bool written = reg32(kBase + fdcan::kNbtp) == kFdcanConfig.nbtp && reg32(kBase + fdcan::kDbtp) == kFdcanConfig.dbtp;
  // Leave initialisation (CCE clears with INIT); the node joins after 11 recessive bits.
  modify(kBase + fdcan::kCccr, fdcan::kCccrInit, 0u);
  const bool running = wait_for(kBase + fdcan::kCccr, fdcan::kCccrInit, 0u, kPolls);
  return written && running ? DriverStatus::kReady : DriverStatus::kFailed;
}

void fdcan_poll() {
  if ((reg32(kBase + fdcan::kPsr) & fdcan::kPsrBo) != 0u && (reg32(kBase + fdcan::kCccr) & fdcan::kCccrInit) != 0u) {
    modify(kBase + fdcan::kCccr, fdcan::kCccrInit, 0u);
    g_counters.recoveries = g_counters.recoveries + 1u;
  }
}

const volatile FdcanCounters& fdcan_counters() { return g_counters; }

}  // namespace fuelpump::targets::stm32g4
