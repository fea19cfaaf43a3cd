#pragma once
// STM32G474 register addresses and bit fields used by this target, written from RM0440
// (reference manual STM32G4 series). Debian 12 packages no STM32G4 CMSIS device header
// (`apt-cache search cmsis` / `apt-cache search stm32` find only stm32flash), so these
// are our own. Cross-checked against ST's public CMSIS device header stm32g474xx.h
// (repository cmsis-device-g4; consulted, not vendored): all base addresses and register
// offsets, and the bit fields of the RCC enables, TIMx_CR1/CR2/SMCR/DIER/SR/EGR/BDTR/AF1/
// ECR, ADC_ISR/CR/CFGR/JSQR/SMPR/CCR, FDCAN_CCCR/NBTP/TDCR/IR/IE/ILS/ILE/RXGFC/RXFnS and
// DBGMCU. From RM0440 alone: TIMx_CCMRx/CCER, FDCAN_DBTP, RCC_CCIPR.FDCANSEL, the IWDG bit
// fields. Sections are cited by their RM0440 titles: chapter numbers differ between
// revisions.
//
// Pure constants: no register access here, so the host unit tests (tests/stm32g474) can
// include this header. Register access is in stm32g4_mmio.hpp (target only).
#include <cstdint>

namespace fuelpump::targets::stm32g4 {

// RCC, reset and clock control (RM0440 "RCC registers"), AHB1 at 0x40021000.
namespace rcc {
inline constexpr std::uintptr_t kBase = 0x40021000u;
inline constexpr std::uintptr_t kCr = kBase + 0x00u;
inline constexpr std::uintptr_t kCfgr = kBase + 0x08u;
inline constexpr std::uintptr_t kPllCfgr = kBase + 0x0Cu;
inline constexpr std::uintptr_t kAhb2Enr = kBase + 0x4Cu;   // RCC_AHB2ENR
inline constexpr std::uintptr_t kApb1Enr1 = kBase + 0x58u;  // RCC_APB1ENR1
inline constexpr std::uintptr_t kApb2Enr = kBase + 0x60u;   // RCC_APB2ENR
inline constexpr std::uintptr_t kCcipr = kBase + 0x88u;     // RCC_CCIPR
inline constexpr std::uintptr_t kCsr = kBase + 0x94u;       // RCC_CSR

inline constexpr std::uint32_t kCrHsiOn = 1u << 8;
inline constexpr std::uint32_t kCrHsiRdy = 1u << 10;
inline constexpr std::uint32_t kCrPllOn = 1u << 24;
inline constexpr std::uint32_t kCrPllRdy = 1u << 25;

inline constexpr std::uint32_t kCfgrSwMask = 0x3u << 0;      // system clock switch
inline constexpr std::uint32_t kCfgrSwPll = 0x3u << 0;
inline constexpr std::uint32_t kCfgrSwsMask = 0x3u << 2;     // switch status
inline constexpr std::uint32_t kCfgrSwsPll = 0x3u << 2;
inline constexpr std::uint32_t kCfgrHpreMask = 0xFu << 4;    // AHB prescaler
inline constexpr std::uint32_t kCfgrHpreDiv1 = 0x0u << 4;
inline constexpr std::uint32_t kCfgrHpreDiv2 = 0x8u << 4;
inline constexpr std::uint32_t kCfgrPpre1Mask = 0x7u << 8;   // APB1 prescaler, 0xx = /1
inline constexpr std::uint32_t kCfgrPpre2Mask = 0x7u << 11;  // APB2 prescaler, 0xx = /1

inline constexpr std::uint32_t kPllCfgrSrcHsi16 = 0x2u << 0;  // PLLSRC
inline constexpr std::uint32_t kPllCfgrMShift = 4;            // PLLM = M - 1, 4 bits
inline constexpr std::uint32_t kPllCfgrNShift = 8;            // PLLN = N, 7 bits
inline constexpr std::uint32_t kPllCfgrREn = 1u << 24;        // PLLREN
inline constexpr std::uint32_t kPllCfgrRShift = 25;           // PLLR: 0 = /2, 1 = /4, ...

// RCC_AHB2ENR: GPIOAEN..GPIOGEN are bits 0..6.
inline constexpr std::uint32_t kAhb2EnrGpioEn(std::uint32_t port) { return 1u << port; }
inline constexpr std::uint32_t kAhb2EnrAdc12En = 1u << 13;
// RCC_APB1ENR1.
inline constexpr std::uint32_t kApb1Enr1Tim4En = 1u << 2;
inline constexpr std::uint32_t kApb1Enr1FdcanEn = 1u << 25;
inline constexpr std::uint32_t kApb1Enr1PwrEn = 1u << 28;
// RCC_APB2ENR.
inline constexpr std::uint32_t kApb2EnrTim1En = 1u << 11;
inline constexpr std::uint32_t kApb2EnrTim8En = 1u << 13;
// RCC_CCIPR.FDCANSEL[25:24]: 00 HSE, 01 PLLQ, 10 PCLK1.
inline constexpr std::uint32_t kCciprFdcanSelMask = 0x3u << 24;
inline constexpr std::uint32_t kCciprFdcanSelPclk1 = 0x2u << 24;
// RCC_CSR.
inline constexpr std::uint32_t kCsrLsiOn = 1u << 0;
inline constexpr std::uint32_t kCsrLsiRdy = 1u << 1;
}  // namespace rcc

// PWR, power control (RM0440 "PWR registers"), APB1 at 0x40007000.
namespace pwr {
inline constexpr std::uintptr_t kBase = 0x40007000u;
inline constexpr std::uintptr_t kCr1 = kBase + 0x00u;
inline constexpr std::uintptr_t kSr2 = kBase + 0x14u;
inline constexpr std::uintptr_t kCr5 = kBase + 0x80u;

inline constexpr std::uint32_t kCr1VosMask = 0x3u << 9;
inline constexpr std::uint32_t kCr1VosRange1 = 0x1u << 9;
inline constexpr std::uint32_t kSr2Vosf = 1u << 10;   // regulator still changing range
inline constexpr std::uint32_t kCr5R1Mode = 1u << 8;  // 1: range 1 normal, 0: range 1 boost
}  // namespace pwr

// FLASH interface (RM0440 "FLASH registers"), AHB1 at 0x40022000.
namespace flash {
inline constexpr std::uintptr_t kBase = 0x40022000u;
inline constexpr std::uintptr_t kAcr = kBase + 0x00u;

inline constexpr std::uint32_t kAcrLatencyMask = 0xFu << 0;
inline constexpr std::uint32_t kAcrPrftEn = 1u << 8;
inline constexpr std::uint32_t kAcrIcEn = 1u << 9;
inline constexpr std::uint32_t kAcrDcEn = 1u << 10;
}  // namespace flash

// GPIO (RM0440 "GPIO registers"), AHB2: port A at 0x48000000, one port per 0x400.
namespace gpio {
inline constexpr std::uintptr_t kPortABase = 0x48000000u;
inline constexpr std::uintptr_t kPortStride = 0x400u;
inline constexpr std::uintptr_t kModer = 0x00u;    // 2 bits/pin: 00 in, 01 out, 10 AF, 11 analog
inline constexpr std::uintptr_t kOtyper = 0x04u;   // 1 bit/pin: 0 push-pull, 1 open-drain
inline constexpr std::uintptr_t kOspeedr = 0x08u;  // 2 bits/pin: 00 low .. 11 very high
inline constexpr std::uintptr_t kPupdr = 0x0Cu;    // 2 bits/pin: 00 none, 01 up, 10 down
inline constexpr std::uintptr_t kIdr = 0x10u;
inline constexpr std::uintptr_t kOdr = 0x14u;
inline constexpr std::uintptr_t kBsrr = 0x18u;
inline constexpr std::uintptr_t kAfrl = 0x20u;     // 4 bits/pin, pins 0..7
inline constexpr std::uintptr_t kAfrh = 0x24u;     // 4 bits/pin, pins 8..15
inline constexpr std::uintptr_t port_base(std::uint32_t port) { return kPortABase + kPortStride * port; }
}  // namespace gpio

// Timers. Offsets common to TIM1/TIM8 (RM0440 "TIM1/TIM8/TIM20 registers") and
// TIM2..TIM5 (RM0440 "TIM2/TIM3/TIM4/TIM5 registers"); the advanced-only registers are
// marked. Bases: TIM1 0x40012C00 and TIM8 0x40013400 (APB2), TIM4 0x40000800 (APB1).
namespace tim {
inline constexpr std::uintptr_t kTim1Base = 0x40012C00u;
inline constexpr std::uintptr_t kTim8Base = 0x40013400u;
inline constexpr std::uintptr_t kTim4Base = 0x40000800u;

inline constexpr std::uintptr_t kCr1 = 0x00u;
inline constexpr std::uintptr_t kCr2 = 0x04u;
inline constexpr std::uintptr_t kSmcr = 0x08u;
inline constexpr std::uintptr_t kDier = 0x0Cu;
inline constexpr std::uintptr_t kSr = 0x10u;
inline constexpr std::uintptr_t kEgr = 0x14u;
inline constexpr std::uintptr_t kCcmr1 = 0x18u;
inline constexpr std::uintptr_t kCcmr2 = 0x1Cu;
inline constexpr std::uintptr_t kCcer = 0x20u;
inline constexpr std::uintptr_t kCnt = 0x24u;
inline constexpr std::uintptr_t kPsc = 0x28u;
inline constexpr std::uintptr_t kArr = 0x2Cu;
inline constexpr std::uintptr_t kRcr = 0x30u;   // advanced
inline constexpr std::uintptr_t kCcr1 = 0x34u;
inline constexpr std::uintptr_t kCcr2 = 0x38u;
inline constexpr std::uintptr_t kCcr3 = 0x3Cu;
inline constexpr std::uintptr_t kCcr4 = 0x40u;
inline constexpr std::uintptr_t kBdtr = 0x44u;  // advanced
inline constexpr std::uintptr_t kEcr = 0x58u;   // encoder control
inline constexpr std::uintptr_t kTisel = 0x5Cu;
inline constexpr std::uintptr_t kAf1 = 0x60u;   // TIMx_AF1 (break sources / ETR selection)

// TIMx_CR1.
inline constexpr std::uint32_t kCr1Cen = 1u << 0;
inline constexpr std::uint32_t kCr1Udis = 1u << 1;
inline constexpr std::uint32_t kCr1Urs = 1u << 2;   // only over/underflow set UIF
inline constexpr std::uint32_t kCr1Dir = 1u << 4;   // read-only in centre-aligned mode: 1 = down
inline constexpr std::uint32_t kCr1CmsShift = 5;    // CMS[1:0]
inline constexpr std::uint32_t kCr1CmsCenter1 = 0x1u << 5;
inline constexpr std::uint32_t kCr1Arpe = 1u << 7;
inline constexpr std::uint32_t kCr1CkdShift = 8;    // CKD[1:0]: tDTS = 1, 2, 4 x tCK_INT

// TIMx_CR2. MMS[3:0] = bits 25, 6:4; MMS2[3:0] = bits 23:20 (advanced).
inline constexpr std::uint32_t kCr2MmsEnable = 0x1u << 4;     // TRGO = counter enable
inline constexpr std::uint32_t kCr2Mms2Shift = 20;
inline constexpr std::uint32_t kCr2Mms2Oc4Ref = 0x7u << 20;   // TRGO2 = OC4REF
inline constexpr std::uint32_t kCr2OisMask = 0x0005FF00u;     // OIS1..OIS6 (all 0 = idle low)

// TIMx_SMCR. SMS[3:0] = bits 16, 2:0; TS[4:0] = bits 21:20, 6:4.
inline constexpr std::uint32_t kSmcrSmsEncoder3 = 0x3u;       // encoder mode 3 (x4)
inline constexpr std::uint32_t kSmcrSmsTrigger = 0x6u;        // trigger mode: TRGI starts CNT
inline constexpr std::uint32_t kSmcrTsShiftLow = 4;
inline constexpr std::uint32_t kSmcrTsShiftHigh = 20;
inline constexpr std::uint32_t kSmcrEtfShift = 8;             // ETF[3:0] external trigger filter
inline constexpr std::uint32_t kSmcrEtp = 1u << 15;           // ETR inverted
// TS[4:0] for ITRx: 00000..00011 = ITR0..ITR3, 01000..01110 = ITR4..ITR10 (00100..00111
// are TI1F_ED, TI1FP1, TI2FP2, ETRF); TS[2:0] goes to bits 6:4, TS[4:3] to bits 21:20.
inline constexpr std::uint32_t smcr_ts_itr(std::uint32_t itr) {
  const std::uint32_t ts = itr < 4u ? itr : 8u + (itr - 4u);
  return ((ts & 0x7u) << kSmcrTsShiftLow) | ((ts >> 3) << kSmcrTsShiftHigh);
}
// RM0440 "TIMx internal trigger connection": for TIM8, ITR0 = TIM1 TRGO.
inline constexpr std::uint32_t kTim8ItrTim1 = 0u;

// TIMx_DIER.
inline constexpr std::uint32_t kDierBie = 1u << 7;  // break interrupt

// TIMx_SR (rc_w0: write 0 to clear, 1 leaves a flag alone).
inline constexpr std::uint32_t kSrUif = 1u << 0;
inline constexpr std::uint32_t kSrBif = 1u << 7;
inline constexpr std::uint32_t kSrB2if = 1u << 8;
inline constexpr std::uint32_t kSrSbif = 1u << 13;
inline constexpr std::uint32_t kSrIdxf = 1u << 20;  // encoder index seen
inline constexpr std::uint32_t kSrIerrf = 1u << 22;
inline constexpr std::uint32_t kSrTerrf = 1u << 23;

// TIMx_EGR.
inline constexpr std::uint32_t kEgrUg = 1u << 0;
inline constexpr std::uint32_t kEgrBg = 1u << 7;  // software break

// TIMx_CCMR1/2, output compare: OCxM[3:0] = bits 16 (24), 6:4 (14:12); OCxPE = bit 3 (11).
inline constexpr std::uint32_t kOcModePwm1 = 0x6u;  // active while CNT < CCR (up), CNT <= CCR (down)
inline constexpr std::uint32_t kOcModePwm2 = 0x7u;  // the inverse of PWM mode 1
inline constexpr std::uint32_t ccmr_oc_low(std::uint32_t mode, bool preload) {  // channel 1 / 3
  return ((mode & 0x7u) << 4) | (((mode >> 3) & 0x1u) << 16) | (preload ? (1u << 3) : 0u);
}
inline constexpr std::uint32_t ccmr_oc_high(std::uint32_t mode, bool preload) {  // channel 2 / 4
  return ((mode & 0x7u) << 12) | (((mode >> 3) & 0x1u) << 24) | (preload ? (1u << 11) : 0u);
}
// TIMx_CCMR1, input capture: CCxS = 01 maps ICx on TIx; ICxF[3:0] filter.
inline constexpr std::uint32_t kCcmr1Cc1sTi1 = 0x1u << 0;
inline constexpr std::uint32_t kCcmr1Ic1fShift = 4;
inline constexpr std::uint32_t kCcmr1Cc2sTi2 = 0x1u << 8;
inline constexpr std::uint32_t kCcmr1Ic2fShift = 12;

// TIMx_CCER: per channel n (1..4) CCnE bit 4(n-1), CCnP +1, CCnNE +2, CCnNP +3.
inline constexpr std::uint32_t ccer_ccne(std::uint32_t n) { return 1u << (4u * (n - 1u)); }
inline constexpr std::uint32_t ccer_ccnp(std::uint32_t n) { return 1u << (4u * (n - 1u) + 1u); }
inline constexpr std::uint32_t ccer_ccnne(std::uint32_t n) { return 1u << (4u * (n - 1u) + 2u); }
inline constexpr std::uint32_t ccer_ccnnp(std::uint32_t n) { return 1u << (4u * (n - 1u) + 3u); }

// TIMx_BDTR (advanced).
inline constexpr std::uint32_t kBdtrDtgMask = 0xFFu;
inline constexpr std::uint32_t kBdtrLockShift = 8;   // LOCK[1:0], writable once after reset
inline constexpr std::uint32_t kBdtrOssi = 1u << 10;
inline constexpr std::uint32_t kBdtrOssr = 1u << 11;
inline constexpr std::uint32_t kBdtrBke = 1u << 12;
inline constexpr std::uint32_t kBdtrBkp = 1u << 13;  // 0: BRK active low
inline constexpr std::uint32_t kBdtrAoe = 1u << 14;
inline constexpr std::uint32_t kBdtrMoe = 1u << 15;
inline constexpr std::uint32_t kBdtrBkfShift = 16;   // BKF[3:0]

// TIMx_AF1 (TIM1/TIM8 layout): BKINE bit 0 (BKIN pin feeds BRK), BKINP bit 9.
inline constexpr std::uint32_t kAf1Bkine = 1u << 0;
inline constexpr std::uint32_t kAf1Bkinp = 1u << 9;

// TIMx_ECR (encoder index): IE bit 0, IDIR[1:0] bits 2:1, FIDX bit 5, IPOS[1:0] bits 7:6.
inline constexpr std::uint32_t kEcrIe = 1u << 0;
inline constexpr std::uint32_t kEcrIdirShift = 1;
inline constexpr std::uint32_t kEcrFidx = 1u << 5;
inline constexpr std::uint32_t kEcrIposShift = 6;
}  // namespace tim

// ADC1/ADC2 (RM0440 "ADC registers (for each ADC)" and "ADC common registers"), AHB2:
// ADC1 at 0x50000000, ADC2 at 0x50000100, ADC1/2 common block at 0x50000300.
namespace adc {
inline constexpr std::uintptr_t kAdc1Base = 0x50000000u;
inline constexpr std::uintptr_t kAdc2Base = 0x50000100u;
inline constexpr std::uintptr_t kCommon12Base = 0x50000300u;

inline constexpr std::uintptr_t kIsr = 0x00u;
inline constexpr std::uintptr_t kIer = 0x04u;
inline constexpr std::uintptr_t kCr = 0x08u;
inline constexpr std::uintptr_t kCfgr = 0x0Cu;
inline constexpr std::uintptr_t kCfgr2 = 0x10u;
inline constexpr std::uintptr_t kSmpr1 = 0x14u;   // SMP0..SMP9, 3 bits each
inline constexpr std::uintptr_t kSmpr2 = 0x18u;   // SMP10..SMP18
inline constexpr std::uintptr_t kJsqr = 0x4Cu;
inline constexpr std::uintptr_t kJdr1 = 0x80u;    // JDR1..JDR4 at 0x80, 0x84, 0x88, 0x8C
inline constexpr std::uintptr_t kDifsel = 0xB0u;
inline constexpr std::uintptr_t kCommonCcr = 0x08u;  // ADC12_CCR, relative to kCommon12Base

// ADC_ISR (rc_w1: write 1 to clear) and ADC_IER (same bit positions, ...IE).
inline constexpr std::uint32_t kIsrAdrdy = 1u << 0;
inline constexpr std::uint32_t kIsrOvr = 1u << 4;
inline constexpr std::uint32_t kIsrJeoc = 1u << 5;
inline constexpr std::uint32_t kIsrJeos = 1u << 6;
inline constexpr std::uint32_t kIsrJqovf = 1u << 10;
inline constexpr std::uint32_t kIerJeosie = 1u << 6;

// ADC_CR (reset value 0x20000000: DEEPPWD set).
inline constexpr std::uint32_t kCrAden = 1u << 0;
inline constexpr std::uint32_t kCrAddis = 1u << 1;
inline constexpr std::uint32_t kCrJadstart = 1u << 3;
inline constexpr std::uint32_t kCrJadstp = 1u << 5;
inline constexpr std::uint32_t kCrAdvregen = 1u << 28;
inline constexpr std::uint32_t kCrDeeppwd = 1u << 29;
inline constexpr std::uint32_t kCrAdcaldif = 1u << 30;
inline constexpr std::uint32_t kCrAdcal = 1u << 31;

// ADC_CFGR (reset value 0x80000000: JQDIS set). RES[1:0] bits 4:3 (00 = 12 bit),
// ALIGN bit 15 (0 = right), JQDIS bit 31 (injected queue disabled).
inline constexpr std::uint32_t kCfgrResShift = 3;
inline constexpr std::uint32_t kCfgrAlign = 1u << 15;
inline constexpr std::uint32_t kCfgrJqdis = 1u << 31;

// ADC_JSQR: JL[1:0] 1:0 (length - 1), JEXTSEL[4:0] 6:2, JEXTEN[1:0] 8:7,
// JSQ1 13:9, JSQ2 19:15, JSQ3 25:21, JSQ4 31:27.
inline constexpr std::uint32_t kJsqrJextselShift = 2;
inline constexpr std::uint32_t kJsqrJextenShift = 7;
inline constexpr std::uint32_t kJsqrJextenRising = 0x1u;
inline constexpr std::uint32_t jsqr_jsq_shift(std::uint32_t rank) {  // rank 1..4
  return rank == 1u ? 9u : (rank == 2u ? 15u : (rank == 3u ? 21u : 27u));
}
// RM0440 "ADC1 and ADC2 - External trigger for injected channels": JEXTSEL 8 = TIM1_TRGO2.
inline constexpr std::uint32_t kJextselTim1Trgo2 = 8u;

// ADC_SMPRx.SMPn codes (ADC clock cycles of sampling).
inline constexpr std::uint32_t kSmp2_5 = 0u;
inline constexpr std::uint32_t kSmp6_5 = 1u;
inline constexpr std::uint32_t kSmp12_5 = 2u;
inline constexpr std::uint32_t kSmp24_5 = 3u;
inline constexpr std::uint32_t kSmp47_5 = 4u;

// ADC12_CCR: DUAL[4:0] 4:0 (00000 independent), CKMODE[1:0] 17:16
// (00 async kernel clock, 01 HCLK/1, 10 HCLK/2, 11 HCLK/4).
inline constexpr std::uint32_t kCcrCkmodeShift = 16;
inline constexpr std::uint32_t kCcrCkmodeHclkDiv4 = 0x3u;
}  // namespace adc

// FDCAN1 (RM0440 "FDCAN registers"), APB1 at 0x40006400; the clock divider CKDIV of
// all instances at 0x40006500; the message RAM (SRAMCAN) at 0x4000A400 (FDCAN1 uses
// the first 0x350 bytes, RM0440 "Message RAM": fixed layout, no configurable offsets).
namespace fdcan {
inline constexpr std::uintptr_t kFdcan1Base = 0x40006400u;
inline constexpr std::uintptr_t kCkdiv = 0x40006500u;
inline constexpr std::uintptr_t kSramBase = 0x4000A400u;

inline constexpr std::uintptr_t kDbtp = 0x0Cu;
inline constexpr std::uintptr_t kTest = 0x10u;
inline constexpr std::uintptr_t kCccr = 0x18u;
inline constexpr std::uintptr_t kNbtp = 0x1Cu;
inline constexpr std::uintptr_t kEcr = 0x40u;
inline constexpr std::uintptr_t kPsr = 0x44u;
inline constexpr std::uintptr_t kTdcr = 0x48u;
inline constexpr std::uintptr_t kIr = 0x50u;
inline constexpr std::uintptr_t kIe = 0x54u;
inline constexpr std::uintptr_t kIls = 0x58u;
inline constexpr std::uintptr_t kIle = 0x5Cu;
inline constexpr std::uintptr_t kRxgfc = 0x80u;
inline constexpr std::uintptr_t kRxf0s = 0x90u;
inline constexpr std::uintptr_t kRxf0a = 0x94u;
inline constexpr std::uintptr_t kRxf1s = 0x98u;
inline constexpr std::uintptr_t kRxf1a = 0x9Cu;
inline constexpr std::uintptr_t kTxbc = 0xC0u;

// FDCAN_CCCR (reset value 0x00000001: INIT set).
inline constexpr std::uint32_t kCccrInit = 1u << 0;
inline constexpr std::uint32_t kCccrCce = 1u << 1;
inline constexpr std::uint32_t kCccrCsa = 1u << 3;
inline constexpr std::uint32_t kCccrCsr = 1u << 4;
inline constexpr std::uint32_t kCccrDar = 1u << 6;
inline constexpr std::uint32_t kCccrFdoe = 1u << 8;
inline constexpr std::uint32_t kCccrBrse = 1u << 9;

// FDCAN_NBTP: NSJW[6:0] 31:25, NBRP[8:0] 24:16, NTSEG1[7:0] 15:8, NTSEG2[6:0] 6:0,
// each field = value - 1.
inline constexpr std::uint32_t kNbtpNsjwShift = 25;
inline constexpr std::uint32_t kNbtpNbrpShift = 16;
inline constexpr std::uint32_t kNbtpNtseg1Shift = 8;
inline constexpr std::uint32_t kNbtpNtseg2Shift = 0;
// FDCAN_DBTP: TDC bit 23, DBRP[4:0] 20:16, DTSEG1[4:0] 12:8, DTSEG2[3:0] 7:4,
// DSJW[3:0] 3:0, each field = value - 1.
inline constexpr std::uint32_t kDbtpTdc = 1u << 23;
inline constexpr std::uint32_t kDbtpDbrpShift = 16;
inline constexpr std::uint32_t kDbtpDtseg1Shift = 8;
inline constexpr std::uint32_t kDbtpDtseg2Shift = 4;
inline constexpr std::uint32_t kDbtpDsjwShift = 0;
// FDCAN_TDCR: TDCO[6:0] 14:8, TDCF[6:0] 6:0.
inline constexpr std::uint32_t kTdcrTdcoShift = 8;

// FDCAN_PSR.
inline constexpr std::uint32_t kPsrBo = 1u << 7;

// FDCAN_IR / FDCAN_IE (same positions).
inline constexpr std::uint32_t kIrRf0n = 1u << 0;
inline constexpr std::uint32_t kIrRf0l = 1u << 2;
inline constexpr std::uint32_t kIrRf1n = 1u << 3;
inline constexpr std::uint32_t kIrRf1l = 1u << 5;
inline constexpr std::uint32_t kIrBo = 1u << 19;
// FDCAN_ILE.
inline constexpr std::uint32_t kIleEint0 = 1u << 0;

// FDCAN_RXGFC: RRFE 0, RRFS 1, ANFE[1:0] 3:2, ANFS[1:0] 5:4, F1OM 8, F0OM 9,
// LSS[4:0] 20:16, LSE[3:0] 27:24.
inline constexpr std::uint32_t kRxgfcRrfe = 1u << 0;
inline constexpr std::uint32_t kRxgfcRrfs = 1u << 1;
inline constexpr std::uint32_t kRxgfcAnfeShift = 2;
inline constexpr std::uint32_t kRxgfcAnfsShift = 4;
inline constexpr std::uint32_t kRxgfcF1om = 1u << 8;
inline constexpr std::uint32_t kRxgfcF0om = 1u << 9;
inline constexpr std::uint32_t kRxgfcLssShift = 16;
inline constexpr std::uint32_t kRxgfcLseShift = 24;
inline constexpr std::uint32_t kAnfReject = 0x2u;  // non-matching frames: 00 FIFO0, 01 FIFO1, 1x reject

// FDCAN_RXFnS: FnFL[3:0] 3:0, FnGI[1:0] 9:8, FnF 24, RFnL 25. FDCAN_RXFnA: FnAI[2:0].
inline constexpr std::uint32_t kRxfsFillMask = 0xFu;
inline constexpr std::uint32_t kRxfsGetShift = 8;
inline constexpr std::uint32_t kRxfsGetMask = 0x3u;

// Message RAM, RM0440 "Message RAM" (the G4 layout, in bytes from the instance start).
inline constexpr std::uintptr_t kRamStandardFilters = 0x000u;  // 28 x 1 word
inline constexpr std::uintptr_t kRamExtendedFilters = 0x070u;  // 8 x 2 words
inline constexpr std::uintptr_t kRamRxFifo0 = 0x0B0u;          // 3 x 18 words
inline constexpr std::uintptr_t kRamRxFifo1 = 0x188u;          // 3 x 18 words
inline constexpr std::uintptr_t kRamTxEventFifo = 0x260u;      // 3 x 2 words
inline constexpr std::uintptr_t kRamTxBuffers = 0x278u;        // 3 x 18 words
inline constexpr std::uintptr_t kRamInstanceBytes = 0x350u;
inline constexpr std::uint32_t kStandardFilterCount = 28u;
inline constexpr std::uint32_t kRxFifoElements = 3u;
inline constexpr std::uint32_t kRxElementWords = 18u;          // 2 header words + 64 data bytes
static_assert(kRamExtendedFilters == kRamStandardFilters + 28u * 4u, "standard filter list");
static_assert(kRamRxFifo0 == kRamExtendedFilters + 8u * 8u, "extended filter list");
static_assert(kRamRxFifo1 == kRamRxFifo0 + 3u * 72u, "Rx FIFO 0");
static_assert(kRamTxEventFifo == kRamRxFifo1 + 3u * 72u, "Rx FIFO 1");
static_assert(kRamTxBuffers == kRamTxEventFifo + 3u * 8u, "Tx event FIFO");
static_assert(kRamInstanceBytes == kRamTxBuffers + 3u * 72u, "Tx buffers");
}  // namespace fdcan

// IWDG (RM0440 "IWDG registers"), APB1 at 0x40003000.
namespace iwdg {
inline constexpr std::uintptr_t kBase = 0x40003000u;
inline constexpr std::uintptr_t kKr = kBase + 0x00u;
inline constexpr std::uintptr_t kPr = kBase + 0x04u;    // PR[2:0]: 4 << PR (111 = /256)
inline constexpr std::uintptr_t kRlr = kBase + 0x08u;   // RL[11:0], reset 0xFFF
inline constexpr std::uintptr_t kSr = kBase + 0x0Cu;    // PVU 0, RVU 1, WVU 2
inline constexpr std::uintptr_t kWinr = kBase + 0x10u;  // WIN[11:0], reset 0xFFF (no window)

inline constexpr std::uint32_t kKeyReload = 0xAAAAu;
inline constexpr std::uint32_t kKeyAccess = 0x5555u;
inline constexpr std::uint32_t kKeyStart = 0xCCCCu;
inline constexpr std::uint32_t kSrBusyMask = 0x7u;
inline constexpr std::uint32_t kRlrMax = 0xFFFu;
inline constexpr std::uint32_t kWinrDisabled = 0xFFFu;
}  // namespace iwdg

// DBGMCU (RM0440 "DBGMCU registers"), at 0xE0042000.
namespace dbgmcu {
inline constexpr std::uintptr_t kBase = 0xE0042000u;
inline constexpr std::uintptr_t kApb1Fzr1 = kBase + 0x08u;
inline constexpr std::uintptr_t kApb2Fz = kBase + 0x10u;

inline constexpr std::uint32_t kApb1Fzr1Tim4Stop = 1u << 2;
inline constexpr std::uint32_t kApb1Fzr1IwdgStop = 1u << 12;
inline constexpr std::uint32_t kApb2FzTim1Stop = 1u << 11;
inline constexpr std::uint32_t kApb2FzTim8Stop = 1u << 13;
}  // namespace dbgmcu

// Cortex-M4 core peripherals not in ../cortex_m4 (ARMv7-M ARM B3.4 NVIC, C1.8 DWT,
// C1.6.5 DEMCR). The G474 implements 4 priority bits (RM0440 "NVIC").
namespace core {
inline constexpr std::uintptr_t kNvicIser0 = 0xE000E100u;
inline constexpr std::uintptr_t kNvicIcer0 = 0xE000E180u;
inline constexpr std::uintptr_t kNvicIspr0 = 0xE000E200u;
inline constexpr std::uintptr_t kNvicIcpr0 = 0xE000E280u;
inline constexpr std::uintptr_t kNvicIpr0 = 0xE000E400u;  // one byte per IRQ
inline constexpr std::uint32_t kNvicPriorityBits = 4u;

inline constexpr std::uintptr_t kDemcr = 0xE000EDFCu;
inline constexpr std::uint32_t kDemcrTrcena = 1u << 24;
inline constexpr std::uintptr_t kDwtCtrl = 0xE0001000u;
inline constexpr std::uint32_t kDwtCtrlCyccntena = 1u << 0;
inline constexpr std::uintptr_t kDwtCyccnt = 0xE0001004u;
}  // namespace core

// Interrupt lines (RM0440 vector table; stm32g4_vectors.c holds the full table).
namespace irq {
inline constexpr std::uint32_t kAdc1_2 = 18u;
inline constexpr std::uint32_t kFdcan1It0 = 21u;
inline constexpr std::uint32_t kTim1BrkTim15 = 24u;
inline constexpr std::uint32_t kTim8Brk = 43u;
}  // namespace irq

}  // namespace fuelpump::targets::stm32g4
