#pragma once
// Pure configuration of FDCAN1 (host-tested): bit timing from the kernel clock, the
// standard-ID filter elements, the global filter, and the decoding of an Rx FIFO
// element. RM0440 "FDCAN": "Bit timing", "Transmitter delay compensation", "Rx handling",
// "Message RAM" (standard message ID filter element, Rx FIFO element), registers
// FDCAN_NBTP, FDCAN_DBTP, FDCAN_TDCR, FDCAN_RXGFC.
//
// Bus: nominal 1 Mbit/s, data phase 5 Mbit/s (CAN FD with bit-rate switch), kernel
// clock 170 MHz (PCLK1). Both phases use prescaler 1 (one time quantum = one kernel
// clock, as CiA 601-3 recommends for FD: same tq in both phases, the largest number of
// tq), sample point about 80 %:
//   nominal 170 tq = 1 sync + 135 (TSEG1) + 34 (TSEG2), SJW 34  -> 80.0 %
//   data     34 tq = 1 sync +  26        +  7,           SJW 7   -> 79.4 %
// Our command frames (0x200 FuelCommand, 0x201 DriveControl) are classic 8-byte frames;
// FD operation stays enabled so the node also accepts FD frames.
#include <cstdint>

#include "fuelpump/hal/can_frame.hpp"
#include "stm32g4_registers.hpp"

namespace fuelpump::targets::stm32g4 {

struct BitTimingLimits {
  std::uint32_t max_prescaler;
  std::uint32_t max_seg1;
  std::uint32_t max_seg2;
  std::uint32_t max_sjw;
};
// Field widths of FDCAN_NBTP (NBRP 9 bit, NTSEG1 8, NTSEG2 7, NSJW 7) and FDCAN_DBTP
// (DBRP 5, DTSEG1 5, DTSEG2 4, DSJW 4); every field holds value - 1.
inline constexpr BitTimingLimits kNominalLimits{512u, 256u, 128u, 128u};
inline constexpr BitTimingLimits kDataLimits{32u, 32u, 16u, 16u};

struct BitTiming {
  bool ok;
  std::uint32_t prescaler;  // kernel clocks per tq
  std::uint32_t seg1;       // tq before the sample point, after the sync segment (prop + phase 1)
  std::uint32_t seg2;       // tq after the sample point
  std::uint32_t sjw;
  constexpr std::uint32_t tq_per_bit() const { return 1u + seg1 + seg2; }
  constexpr std::uint32_t bitrate(std::uint32_t clock_hz) const { return clock_hz / (prescaler * tq_per_bit()); }
  constexpr std::uint32_t sample_point_permille() const { return (1000u * (1u + seg1)) / tq_per_bit(); }
};

// Smallest prescaler giving an exact bit rate with the bit inside the field limits;
// sample point rounded to the nearest tq; SJW = TSEG2 (as large as the limits allow).
constexpr BitTiming compute_bit_timing(std::uint32_t clock_hz, std::uint32_t bitrate_bps,
                                       std::uint32_t sample_point_permille, const BitTimingLimits& lim) {
  if (bitrate_bps == 0u) return {};
  for (std::uint32_t prescaler = 1; prescaler <= lim.max_prescaler; ++prescaler) {
    const std::uint64_t per_bit = static_cast<std::uint64_t>(prescaler) * bitrate_bps;
    if (clock_hz % per_bit != 0u) continue;
    const auto tq = static_cast<std::uint32_t>(clock_hz / per_bit);
    if (tq < 4u || tq > 1u + lim.max_seg1 + lim.max_seg2) continue;
    const std::uint32_t before_sample = (tq * sample_point_permille + 500u) / 1000u;  // sync + seg1
    if (before_sample < 2u || before_sample >= tq) continue;
    const std::uint32_t seg1 = before_sample - 1u;
    const std::uint32_t seg2 = tq - before_sample;
    if (seg1 > lim.max_seg1 || seg2 > lim.max_seg2) continue;
    const std::uint32_t sjw = seg2 < lim.max_sjw ? seg2 : lim.max_sjw;
    return {true, prescaler, seg1, seg2, sjw};
  }
  return {};
}

constexpr std::uint32_t nbtp_value(const BitTiming& t) {
  return ((t.sjw - 1u) << fdcan::kNbtpNsjwShift) | ((t.prescaler - 1u) << fdcan::kNbtpNbrpShift) |
         ((t.seg1 - 1u) << fdcan::kNbtpNtseg1Shift) | ((t.seg2 - 1u) << fdcan::kNbtpNtseg2Shift);
}

constexpr std::uint32_t dbtp_value(const BitTiming& t, bool delay_compensation) {
  return (delay_compensation ? fdcan::kDbtpTdc : 0u) | ((t.prescaler - 1u) << fdcan::kDbtpDbrpShift) |
         ((t.seg1 - 1u) << fdcan::kDbtpDtseg1Shift) | ((t.seg2 - 1u) << fdcan::kDbtpDtseg2Shift) |
         ((t.sjw - 1u) << fdcan::kDbtpDsjwShift);
}

// Transmitter delay compensation: the secondary sample point sits at the measured
// transmitter delay + TDCO; TDCO = the data-phase sample point in kernel clocks
// ((1 + DTSEG1) x DBRP), TDCF = 0 (no filter window). Needed above about 1 Mbit/s.
constexpr std::uint32_t tdcr_value(const BitTiming& data) {
  return ((data.prescaler * (1u + data.seg1)) & 0x7Fu) << fdcan::kTdcrTdcoShift;
}

// Standard message ID filter element (one word): SFT[1:0] 31:30, SFEC[2:0] 29:27,
// SFID1[10:0] 26:16, SFID2[10:0] 10:0.
enum class FilterType : std::uint32_t { kRange = 0u, kDualId = 1u, kClassic = 2u, kDisabled = 3u };
enum class FilterAction : std::uint32_t {
  kDisable = 0u,
  kStoreFifo0 = 1u,
  kStoreFifo1 = 2u,
  kReject = 3u,
  kPriority = 4u,
  kPriorityFifo0 = 5u,
  kPriorityFifo1 = 6u,
};

constexpr std::uint32_t standard_filter_element(FilterType type, FilterAction action, std::uint32_t sfid1,
                                                std::uint32_t sfid2) {
  return (static_cast<std::uint32_t>(type) << 30) | (static_cast<std::uint32_t>(action) << 27) |
         ((sfid1 & 0x7FFu) << 16) | (sfid2 & 0x7FFu);
}

inline constexpr std::uint32_t kIdFuelCommand = 0x200u;   // hal/protocol messages.hpp
inline constexpr std::uint32_t kIdDriveControl = 0x201u;

// Our list: 0x200 -> Rx FIFO 0 (the 2 kHz flow demand), 0x201 -> Rx FIFO 1 (10 ms drive
// control), each a classic filter with the full 11-bit mask; everything else rejected
// by the global filter.
inline constexpr std::uint32_t kStandardFilterCountUsed = 2u;
inline constexpr std::uint32_t kStandardFilters[kStandardFilterCountUsed] = {
    standard_filter_element(FilterType::kClassic, FilterAction::kStoreFifo0, kIdFuelCommand, 0x7FFu),
    standard_filter_element(FilterType::kClassic, FilterAction::kStoreFifo1, kIdDriveControl, 0x7FFu),
};

// FDCAN_RXGFC: LSS = 2 standard elements, LSE = 0, non-matching standard and extended
// frames rejected, remote frames rejected, both FIFOs in blocking mode (a full FIFO
// drops the new frame and flags RFnL, which we count).
constexpr std::uint32_t rxgfc_value(std::uint32_t standard_elements) {
  return (standard_elements << fdcan::kRxgfcLssShift) | (0u << fdcan::kRxgfcLseShift) |
         (fdcan::kAnfReject << fdcan::kRxgfcAnfsShift) | (fdcan::kAnfReject << fdcan::kRxgfcAnfeShift) |
         fdcan::kRxgfcRrfs | fdcan::kRxgfcRrfe;
}

// What the hardware would do with an 11-bit identifier under a standard filter element
// (RM0440 "Acceptance filtering"): kDisable when the element does not match.
constexpr FilterAction filter_match(std::uint32_t element, std::uint32_t id) {
  const auto type = static_cast<FilterType>(element >> 30);
  const auto action = static_cast<FilterAction>((element >> 27) & 0x7u);
  const std::uint32_t id1 = (element >> 16) & 0x7FFu;
  const std::uint32_t id2 = element & 0x7FFu;
  bool hit = false;
  switch (type) {
    case FilterType::kRange: hit = id >= id1 && id <= id2; break;
    case FilterType::kDualId: hit = id == id1 || id == id2; break;
    case FilterType::kClassic: hit = (id & id2) == (id1 & id2); break;
    case FilterType::kDisabled: default: hit = false; break;
  }
  return hit ? action : FilterAction::kDisable;
}

// Rx FIFO element (RM0440 "Rx FIFO element"): R0 = ESI 31, XTD 30, RTR 29, ID[28:0]
// (an 11-bit ID in bits 28:18); R1 = ANMF 31, FIDX[6:0] 30:24, FDF 21, BRS 20,
// DLC[3:0] 19:16, RXTS[15:0]; then the data bytes, little endian, 4 per word.
using Frame = fuelpump::hal::CanFrame;

constexpr Frame decode_rx_element(const std::uint32_t (&words)[fdcan::kRxElementWords]) {
  Frame f{};
  const std::uint32_t r0 = words[0];
  const std::uint32_t r1 = words[1];
  const bool xtd = (r0 & (1u << 30)) != 0u;
  f.id = xtd ? ((r0 & hal::kCanEffMask) | hal::kCanEffFlag) : ((r0 >> 18) & hal::kCanSffMask);
  f.fd = (r1 & (1u << 21)) != 0u;
  const auto dlc = static_cast<std::uint8_t>((r1 >> 16) & 0xFu);
  f.len = f.fd ? hal::fd_dlc_to_len(dlc) : (dlc > 8u ? std::uint8_t{8} : dlc);
  for (std::uint32_t i = 0; i < f.len; ++i) {
    f.data[i] = static_cast<std::uint8_t>((words[2u + i / 4u] >> (8u * (i % 4u))) & 0xFFu);
  }
  return f;
}

struct FdcanConfig {
  bool ok;
  BitTiming nominal;
  BitTiming data;
  std::uint32_t nbtp;
  std::uint32_t dbtp;
  std::uint32_t tdcr;
  std::uint32_t cccr;   // FD operation + bit-rate switching, with INIT and CCE
  std::uint32_t rxgfc;
  std::uint32_t ie;
  std::uint32_t ils;    // every group on interrupt line 0
  std::uint32_t ile;
};

constexpr FdcanConfig make_fdcan_config(std::uint32_t kernel_clock_hz, std::uint32_t nominal_bps,
                                        std::uint32_t data_bps, std::uint32_t sample_point_permille) {
  FdcanConfig c{};
  c.nominal = compute_bit_timing(kernel_clock_hz, nominal_bps, sample_point_permille, kNominalLimits);
  c.data = compute_bit_timing(kernel_clock_hz, data_bps, sample_point_permille, kDataLimits);
  c.ok = c.nominal.ok && c.data.ok;
  if (!c.ok) return c;
  c.nbtp = nbtp_value(c.nominal);
  c.dbtp = dbtp_value(c.data, true);
  c.tdcr = tdcr_value(c.data);
  c.cccr = fdcan::kCccrInit | fdcan::kCccrCce | fdcan::kCccrFdoe | fdcan::kCccrBrse;
  c.rxgfc = rxgfc_value(kStandardFilterCountUsed);
  c.ie = fdcan::kIrRf0n | fdcan::kIrRf0l | fdcan::kIrRf1n | fdcan::kIrRf1l | fdcan::kIrBo;
  c.ils = 0u;
  c.ile = fdcan::kIleEint0;
  return c;
}

}  // namespace fuelpump::targets::stm32g4
