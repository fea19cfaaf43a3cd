#pragma once
// The STM32G474 board under the one application (firmware/app/firmware_app.hpp):
//
//   FDCAN1_IT0 interrupt   fdcan_isr(): Rx FIFO 0/1 elements -> rx ring
//   main loop              main_loop_pass(): rx ring -> command queue; Tx queue ->
//                          FDCAN Tx FIFO (never in an interrupt, never waits)
//   ADC1_2 interrupt       adc_isr(): the queued commands -> FirmwareApp::on_command,
//                          ADC injected data + encoder -> the sample ->
//                          FirmwareApp::fast_step -> duties -> TIM1/TIM8 CCR (or MOE = 0)
//
// Concurrency (one core): the application is only ever called from the ADC
// interrupt, so it never runs in two contexts at once and needs no locking. The
// main loop only moves frames between single-producer single-consumer rings
// (stm32g4_frame_ring.hpp): frames reach on_command at the start of the next fast
// step (at most 50 us later, stamped with that step's clock), and the frames the
// application sends are queued and written to the FDCAN by the main loop. The
// interrupt's extra work is bounded: kCommandsPerPeriod frames per pass. poll()
// is not needed: a fast step runs every 50 us and tests the command timeouts
// itself; if the fast loop stops, the IWDG (refreshed only by it) resets the MCU.
//
// The register blocks are parameters (BoardRegisters): the image passes the
// RM0440 addresses, the host tests (tests/stm32g474) arrays standing in for them.
#include <atomic>
#include <cstdint>

#include "fuelpump/app/firmware_app.hpp"
#include "fuelpump/hal/can_frame.hpp"
#include "stm32g4_adc_config.hpp"
#include "stm32g4_board_config.hpp"
#include "stm32g4_encoder_config.hpp"
#include "stm32g4_fdcan_config.hpp"
#include "stm32g4_frame_ring.hpp"
#include "stm32g4_pwm_config.hpp"
#include "stm32g4_registers.hpp"

namespace fuelpump::targets::stm32g4 {

// Base addresses of the blocks the board glue touches at run time.
struct BoardRegisters {
  std::uintptr_t adc1;
  std::uintptr_t adc2;
  std::uintptr_t tim1;
  std::uintptr_t tim8;
  std::uintptr_t tim4;       // encoder
  std::uintptr_t fdcan;      // FDCAN1 registers
  std::uintptr_t fdcan_ram;  // FDCAN1's part of the message RAM
};
inline constexpr BoardRegisters kBoardRegisters{adc::kAdc1Base, adc::kAdc2Base, tim::kTim1Base, tim::kTim8Base,
                                                tim::kTim4Base, fdcan::kFdcan1Base, fdcan::kSramBase};

inline volatile std::uint32_t& word(std::uintptr_t address) {
  return *reinterpret_cast<volatile std::uint32_t*>(address);
}

// ---- constants the glue and its tests share ----------------------------------------

// The board clock: one tick per completed ADC sequence (= PWM period).
inline constexpr std::uint64_t kPeriod_us = 1'000'000u / board::kPwm_Hz;
static_assert(kPeriod_us * board::kPwm_Hz == 1'000'000u, "the PWM period is a whole number of microseconds");

// Frames handed to on_command per fast step: FuelCommand comes every 10 periods and
// DriveControl every 200, so 4 drains any burst the 8-frame queue can hold in 2 steps.
inline constexpr std::uint32_t kCommandsPerPeriod = 4u;

// Offset tolerance: within +-5 % of full scale of mid-scale (+-205 counts).
inline constexpr float kOffsetTolerance_counts = 0.05F * static_cast<float>(1u << board::kAdcBits);

// FDCAN Tx FIFO registers and fields (RM0440 "FDCAN_TXFQS", "FDCAN_TXBAR", "Tx buffer
// element"): TFFL[2:0] free level 2:0, TFQPI[1:0] put index 17:16, TFQF full 21.
namespace fdcan_tx {
inline constexpr std::uintptr_t kTxfqs = 0xC4u;
inline constexpr std::uintptr_t kTxbar = 0xCCu;
inline constexpr std::uint32_t kFreeLevelMask = 0x7u;
inline constexpr std::uint32_t kPutIndexShift = 16u;
inline constexpr std::uint32_t kPutIndexMask = 0x3u;
inline constexpr std::uint32_t kFifoFull = 1u << 21;
inline constexpr std::uint32_t kElements = 3u;
inline constexpr std::uint32_t kElementWords = 18u;
}  // namespace fdcan_tx

// Tx buffer element (T0 = XTD 30, ID 28:0 with an 11-bit ID in 28:18; T1 = FDF 21,
// BRS 20, DLC 19:16; then the data, little endian, 4 bytes per word).
struct TxElement {
  std::uint32_t words[fdcan_tx::kElementWords];
  std::uint32_t used_words;  // 2 + data words
};
constexpr TxElement encode_tx_element(const hal::CanFrame& f) {
  TxElement e{};
  const bool xtd = (f.id & hal::kCanEffFlag) != 0u;
  e.words[0] = xtd ? ((f.id & hal::kCanEffMask) | (1u << 30)) : ((f.id & hal::kCanSffMask) << 18);
  const std::uint8_t len = f.fd ? (f.len > 64u ? std::uint8_t{64} : f.len) : (f.len > 8u ? std::uint8_t{8} : f.len);
  const std::uint8_t dlc = f.fd ? hal::fd_len_to_dlc(len) : len;
  const std::uint8_t padded = f.fd ? hal::fd_dlc_to_len(dlc) : len;  // FD pads up to the DLC's length
  e.words[1] = (f.fd ? (1u << 21) | (1u << 20) : 0u) | (static_cast<std::uint32_t>(dlc) << 16);
  for (std::uint32_t i = 0; i < len; ++i) {
    e.words[2u + i / 4u] |= static_cast<std::uint32_t>(f.data[i]) << (8u * (i % 4u));
  }
  e.used_words = 2u + (static_cast<std::uint32_t>(padded) + 3u) / 4u;
  return e;
}

// Duty -> CCR for the six legs (TIM1 CCR1..3 = a1 b1 c1, TIM8 CCR1..3 = a2 b2 c2):
// duty_to_ccr() (stm32g4_pwm_config.hpp: round(duty x ARR), clamped to the sampling
// limits [ccr_min, ccr_max]). False, and every CCR at 50 %, when any duty is not a number
// in [0, 1] (NaN, infinite, out of range): the caller then forces the outputs off. The
// application never hands out such a duty; this guard does not rely on it.
inline bool duties_to_ccr(const float (&duty)[6], std::uint32_t arr, std::uint32_t ccr_min, std::uint32_t ccr_max,
                          std::uint32_t (&ccr)[6]) {
  bool ok = true;
  for (float d : duty) ok = ok && d >= 0.0F && d <= 1.0F;  // false for NaN
  for (std::uint32_t k = 0; k < 6u; ++k) {
    ccr[k] = ok ? duty_to_ccr(duty[k], arr, ccr_min, ccr_max).value : arr / 2u;
  }
  return ok;
}

// ---- the board --------------------------------------------------------------------

// One 64-bit count of PWM periods as two 32-bit words: the ADC interrupt is the only
// writer; a reader in a lower-priority context retries when the high word moved while
// it read (the interrupt preempts it, never the other way round).
class BoardClock {
 public:
  void tick() {  // ADC interrupt only
    const std::uint32_t lo = lo_.load(std::memory_order_relaxed) + 1u;
    if (lo == 0u) hi_.store(hi_.load(std::memory_order_relaxed) + 1u, std::memory_order_relaxed);
    lo_.store(lo, std::memory_order_release);
  }
  std::uint64_t periods() const {  // any context
    for (;;) {
      const std::uint32_t h1 = hi_.load(std::memory_order_acquire);
      const std::uint32_t lo = lo_.load(std::memory_order_acquire);
      const std::uint32_t h2 = hi_.load(std::memory_order_acquire);
      if (h1 == h2) return (static_cast<std::uint64_t>(h1) << 32) | lo;
    }
  }
  std::uint64_t now_us() const { return periods() * kPeriod_us; }

 private:
  std::atomic<std::uint32_t> lo_{0u};
  std::atomic<std::uint32_t> hi_{0u};
};

using CommandRing = FrameRing<8u>;  // FDCAN interrupt -> main loop, main loop -> ADC interrupt
using TxRing = FrameRing<16u>;      // ADC interrupt -> main loop (3 telemetry frames per 10 ms)

// The application's Outbox on this board: queue, never wait (a full queue drops and
// counts, TxRing::dropped()).
class TxQueueOutbox final : public app::Outbox {
 public:
  explicit TxQueueOutbox(TxRing& ring) : ring_(ring) {}
  void send(const hal::CanFrame& f) override { (void)ring_.push(f); }

 private:
  TxRing& ring_;
};

struct BoardStats {
  std::uint32_t periods;           // ADC passes with a completed sequence
  std::uint32_t spurious;          // ADC interrupt without ADC1 JEOS
  std::uint32_t adc_pair_errors;   // ADC2 had not finished
  std::uint32_t late_updates;      // CCRs written after the valley update
  std::uint32_t fdcan_received;
  std::uint32_t fdcan_fifo_lost;   // RF0L / RF1L
  std::uint32_t fdcan_bus_off;
  std::uint32_t tx_sent;           // frames written to the Tx FIFO
  std::uint32_t outputs_forced_off;  // passes that cleared MOE
};

enum class BoardPhase : std::uint32_t {
  kCalibrating = 0u,  // measuring the current offsets, PWM off, no fast step
  kOff = 1u,          // fast step ran, enable false: MOE = 0
  kRunning = 2u,      // fast step ran, duties in the CCRs, MOE = 1
};

class AppBoard {
 public:
  explicit AppBoard(const BoardRegisters& regs);

  // Before the interrupts run: the one application's configuration (the drive from
  // stm32g4_drive_setup.hpp, the limits and telemetry period AppConfig's defaults).
  void configure(const app::AppConfig& c);

  void fdcan_isr();       // FDCAN1_IT0
  void main_loop_pass();  // every main-loop pass
  void adc_isr();         // ADC1_2: the fast loop, once per PWM period

  // Any context: a board fault for the next fast step (FaultFlag/FaultFlagWide bits,
  // e.g. kFaultOverCurrent from a break input, kFaultLoopOverrun), and MOE = 0 now.
  void report_fault(std::uint32_t fault_bits);
  void force_outputs_off();
  // True when the last ADC pass completed a sequence after an update event it should
  // have preceded, or another sequence is already pending (target wrapper: overrun).
  bool sequence_pending() const;

  const app::FirmwareApp& app() const { return app_; }
  const BoardStats& stats() const { return stats_; }
  BoardPhase phase() const { return phase_; }
  std::uint64_t now_us() const { return clock_.now_us(); }
  bool offsets_done() const { return offsets_.done(); }
  float offset_counts(std::uint32_t k) const { return offset_counts_[k]; }
  std::uint32_t tx_dropped() const { return tx_.dropped() + tx_main_.dropped() + telemetry_dropped_; }
  std::uint32_t rx_dropped() const { return rx_.dropped() + commands_.dropped(); }

 private:
  void drain_rx_fifo(std::uintptr_t status_reg, std::uintptr_t ack_reg, std::uintptr_t fifo_offset);
  void write_tx_fifo();
  void apply(const app::DutyCommand& d);

  BoardRegisters r_;
  app::FirmwareApp app_{};
  BoardClock clock_{};
  CommandRing rx_{};        // FDCAN interrupt -> main loop
  CommandRing commands_{};  // main loop -> ADC interrupt
  TxRing tx_{};             // ADC interrupt -> main loop
  TxQueueOutbox outbox_{tx_};
  // Telemetry: the fast loop leaves a snapshot (a copy) here, the main loop encodes
  // it (the codec's double-precision scaling is soft float on the M4F, about 10k
  // instructions: more than a PWM period) into its own queue.
  app::TelemetrySnapshot telemetry_{};
  std::atomic<bool> telemetry_full_{false};
  std::uint32_t telemetry_dropped_ = 0;  // snapshots the main loop had not taken yet
  TxRing tx_main_{};        // main loop -> main loop (encoded telemetry)
  TxQueueOutbox main_outbox_{tx_main_};
  app::DutyCommand duties_{};
  OffsetCalibration<6> offsets_;
  float offset_counts_[6] = {};
  bool offsets_valid_ = false;
  bool index_seen_ = false;
  std::atomic<std::uint32_t> pending_faults_{0u};
  BoardPhase phase_ = BoardPhase::kCalibrating;
  BoardStats stats_{};
};

}  // namespace fuelpump::targets::stm32g4
