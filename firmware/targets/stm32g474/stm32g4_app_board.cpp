#include "stm32g4_app_board.hpp"

#include "stm32g4_adc.hpp"
#include "stm32g4_encoder.hpp"
#include "stm32g4_pwm.hpp"

namespace fuelpump::targets::stm32g4 {
namespace {

namespace pr = fuelpump::protocol;

static_assert(fuelpump::core::kPhases == 6, "two three-phase sets");
// The core's period is the PWM period: 2 ARR / f_timer = 50 us.
static_assert(2u * kPwmConfig.tim1.arr * board::kPwm_Hz == board::kTimerClock_Hz, "PWM period");
static_assert(kPwmConfig.tim1.arr == kPwmConfig.tim8.arr, "one carrier for both sets");
// The application's overcurrent trip must lie inside what the shunt amplifier can
// measure, or a saturated reading would never trip it.
static_assert(kCurrentScale.nominal_offset_counts * (kCurrentScale.amps_per_count < 0.0F
                                                         ? -kCurrentScale.amps_per_count
                                                         : kCurrentScale.amps_per_count) >
                  app::SensorLimits{}.overcurrent_trip_A,
              "current sensing range below the application's overcurrent trip");

}  // namespace

AppBoard::AppBoard(const BoardRegisters& regs)
    : r_(regs),
      offsets_(board::kOffsetCalibrationSamples, kCurrentScale.nominal_offset_counts, kOffsetTolerance_counts) {
  for (float& o : offset_counts_) o = kCurrentScale.nominal_offset_counts;
  for (float& d : duties_.duty) d = 0.5F;
  duties_.enable = false;
}

void AppBoard::configure(const app::AppConfig& c) { app_.configure(c); }

// ---- FDCAN interrupt --------------------------------------------------------------

void AppBoard::drain_rx_fifo(std::uintptr_t status_reg, std::uintptr_t ack_reg, std::uintptr_t fifo_offset) {
  // Fill level and get index read once; the elements get .. get + fill - 1 are read
  // and acknowledged together by writing the last index (RM0440 "Rx FIFO": the get
  // index moves to FnAI + 1, the fill level drops accordingly).
  const std::uint32_t status = word(r_.fdcan + status_reg);
  std::uint32_t fill = status & fdcan::kRxfsFillMask;
  if (fill > fdcan::kRxFifoElements) fill = fdcan::kRxFifoElements;
  const std::uint32_t get = (status >> fdcan::kRxfsGetShift) & fdcan::kRxfsGetMask;
  std::uint32_t index = get;
  for (std::uint32_t n = 0; n < fill; ++n) {
    index = (get + n) % fdcan::kRxFifoElements;
    const std::uintptr_t element = r_.fdcan_ram + fifo_offset + index * fdcan::kRxElementWords * 4u;
    std::uint32_t words[fdcan::kRxElementWords];
    for (std::uint32_t w = 0; w < fdcan::kRxElementWords; ++w) {
      words[w] = word(element + 4u * w);  // the message RAM takes 32-bit accesses
    }
    (void)rx_.push(decode_rx_element(words));
    ++stats_.fdcan_received;
  }
  if (fill != 0u) word(r_.fdcan + ack_reg) = index;
}

void AppBoard::fdcan_isr() {
  const std::uint32_t ir = word(r_.fdcan + fdcan::kIr);
  word(r_.fdcan + fdcan::kIr) = ir;  // clear what is about to be handled (rc_w1)
  if ((ir & (fdcan::kIrRf0l | fdcan::kIrRf1l)) != 0u) ++stats_.fdcan_fifo_lost;
  if ((ir & fdcan::kIrBo) != 0u) ++stats_.fdcan_bus_off;
  drain_rx_fifo(fdcan::kRxf0s, fdcan::kRxf0a, fdcan::kRamRxFifo0);
  drain_rx_fifo(fdcan::kRxf1s, fdcan::kRxf1a, fdcan::kRamRxFifo1);
}

// ---- main loop --------------------------------------------------------------------

void AppBoard::write_tx_fifo() {
  const std::uint32_t fqs = word(r_.fdcan + fdcan_tx::kTxfqs);
  if ((fqs & fdcan_tx::kFifoFull) != 0u) return;  // the rest waits in the queue for the next pass
  std::uint32_t free = fqs & fdcan_tx::kFreeLevelMask;
  if (free > fdcan_tx::kElements) free = fdcan_tx::kElements;
  const std::uint32_t put = (fqs >> fdcan_tx::kPutIndexShift) & fdcan_tx::kPutIndexMask;
  std::uint32_t requests = 0u;
  hal::CanFrame f{};
  // The fast loop's frames (safe-stop status) first, then the encoded telemetry.
  const auto pop = [&](hal::CanFrame& out) { return tx_.pop(out) || tx_main_.pop(out); };
  for (std::uint32_t n = 0; n < free && pop(f); ++n) {
    const std::uint32_t index = (put + n) % fdcan_tx::kElements;
    const TxElement e = encode_tx_element(f);
    const std::uintptr_t element = r_.fdcan_ram + fdcan::kRamTxBuffers + index * fdcan_tx::kElementWords * 4u;
    for (std::uint32_t w = 0; w < e.used_words; ++w) word(element + 4u * w) = e.words[w];
    requests |= 1u << index;
    ++stats_.tx_sent;
  }
  // One request for all of them: the put index advances by their number, in order.
  if (requests != 0u) word(r_.fdcan + fdcan_tx::kTxbar) = requests;
}

void AppBoard::main_loop_pass() {
  hal::CanFrame f{};
  // Commands: the FDCAN interrupt's ring -> the fast loop's queue (a full queue keeps
  // the frame in the first ring for the next pass).
  while (commands_.size() < 8u && rx_.pop(f)) (void)commands_.push(f);
  if (telemetry_full_.load(std::memory_order_acquire)) {
    const app::TelemetrySnapshot t = telemetry_;
    telemetry_full_.store(false, std::memory_order_release);
    app::send_telemetry(t, main_outbox_);  // encoded here, never in the fast loop
  }
  write_tx_fifo();
}

// ---- ADC interrupt: the fast loop ---------------------------------------------------

void AppBoard::report_fault(std::uint32_t fault_bits) {
  pending_faults_.fetch_or(fault_bits, std::memory_order_relaxed);
  force_outputs_off();
}

void AppBoard::force_outputs_off() {
  word(r_.tim1 + tim::kBdtr) = word(r_.tim1 + tim::kBdtr) & ~tim::kBdtrMoe;
  word(r_.tim8 + tim::kBdtr) = word(r_.tim8 + tim::kBdtr) & ~tim::kBdtrMoe;
}

bool AppBoard::sequence_pending() const { return (word(r_.adc1 + adc::kIsr) & adc::kIsrJeos) != 0u; }

void AppBoard::apply(const app::DutyCommand& d) {
  std::uint32_t ccr[6];
  const bool valid = duties_to_ccr(d.duty, kPwmConfig.tim1.arr, kCcrMin, kCcrMax, ccr);
  // A break input that fired since the last pass: the hardware has cleared MOE; it is
  // not set again before the application has seen the fault (report_fault).
  const std::uint32_t brk = tim::kSrBif | tim::kSrB2if;
  const bool broken = ((word(r_.tim1 + tim::kSr) | word(r_.tim8 + tim::kSr)) & brk) != 0u;
  const bool run = d.enable && valid && !broken;
  if (!run) {
    force_outputs_off();
    for (std::uint32_t& c : ccr) c = kPwmConfig.tim1.ccr_initial;
    ++stats_.outputs_forced_off;
  }
  word(r_.tim1 + tim::kCcr1) = ccr[0];
  word(r_.tim1 + tim::kCcr2) = ccr[1];
  word(r_.tim1 + tim::kCcr3) = ccr[2];
  word(r_.tim8 + tim::kCcr1) = ccr[3];
  word(r_.tim8 + tim::kCcr2) = ccr[4];
  word(r_.tim8 + tim::kCcr3) = ccr[5];
  if (run) {
    // The CCRs are preloaded: on the first enabled period they load at the next
    // valley, until then the outputs run at 50 %.
    word(r_.tim1 + tim::kBdtr) = word(r_.tim1 + tim::kBdtr) | tim::kBdtrMoe;
    word(r_.tim8 + tim::kBdtr) = word(r_.tim8 + tim::kBdtr) | tim::kBdtrMoe;
  }
  if (d.enable && !valid) report_fault(pr::kFaultOutputInvalid);
  phase_ = run ? BoardPhase::kRunning : BoardPhase::kOff;
}

void AppBoard::adc_isr() {
  const bool done1 = (word(r_.adc1 + adc::kIsr) & adc::kIsrJeos) != 0u;
  const bool adc2_done = (word(r_.adc2 + adc::kIsr) & adc::kIsrJeos) != 0u;
  word(r_.adc1 + adc::kIsr) = adc::kIsrJeos | adc::kIsrJeoc;  // rc_w1
  word(r_.adc2 + adc::kIsr) = adc::kIsrJeos | adc::kIsrJeoc;
  if (!done1) {
    ++stats_.spurious;
    return;
  }
  // The previous valley's update flag; set again at the end = the CCRs came late.
  if ((word(r_.tim1 + tim::kSr) & tim::kSrUif) != 0u) word(r_.tim1 + tim::kSr) = ~tim::kSrUif;  // rc_w0

  std::uint32_t raw[6];
  raw[0] = word(r_.adc1 + adc::kJdr1 + 0x0u);
  raw[1] = word(r_.adc1 + adc::kJdr1 + 0x4u);
  raw[2] = word(r_.adc1 + adc::kJdr1 + 0x8u);
  const std::uint32_t raw_vbus = word(r_.adc1 + adc::kJdr1 + 0xCu);
  raw[3] = word(r_.adc2 + adc::kJdr1 + 0x0u);
  raw[4] = word(r_.adc2 + adc::kJdr1 + 0x4u);
  raw[5] = word(r_.adc2 + adc::kJdr1 + 0x8u);
  if ((word(r_.tim4 + tim::kSr) & tim::kSrIdxf) != 0u) {
    word(r_.tim4 + tim::kSr) = ~tim::kSrIdxf;  // rc_w0
    index_seen_ = true;
  }
  const std::uint32_t count = word(r_.tim4 + tim::kCnt) & 0xFFFFu;

  clock_.tick();
  ++stats_.periods;
  const std::uint64_t now_us = clock_.now_us();
  hal::CanFrame f{};
  for (std::uint32_t n = 0; n < kCommandsPerPeriod && commands_.pop(f); ++n) app_.on_command(f, now_us);

  if (!offsets_.done()) {
    // PWM off, no phase current: the readings are the amplifier offsets. No fast step
    // until they are known (51 ms); the commands are taken meanwhile.
    force_outputs_off();
    if (offsets_.add(raw)) {
      for (std::uint32_t k = 0; k < 6u; ++k) offset_counts_[k] = offsets_.offset(k);
      offsets_valid_ = offsets_.valid();
    }
    phase_ = BoardPhase::kCalibrating;
    return;
  }

  fuelpump::core::SensorInputs<float> s{};
  for (std::uint32_t k = 0; k < 6u; ++k) s.i_phase_A[k] = counts_to_amps(raw[k], offset_counts_[k], kCurrentScale);
  s.theta_m_rad = encoder_angle_rad(count, kEncoderCountsPerTurn, board::kEncoderIndexOffset_rad);
  s.vdc_V = static_cast<float>(raw_vbus) * kBusVoltsPerCount;  // the application's gate judges it
  // No flowmeter input on this board: 0 (in range, so the gate passes it). The core
  // does not read it; TelemetryFlow's measured-flow signal reads 0 from this board.
  s.flowmeter_m3_s = 0.0F;

  std::uint32_t board_faults = pending_faults_.exchange(0u, std::memory_order_relaxed);
  if (!adc2_done) {
    ++stats_.adc_pair_errors;
    board_faults |= pr::kFaultSensorInvalid;
  }
  if (!offsets_valid_) board_faults |= pr::kFaultSensorInvalid;
  // Not a fault of the sensor, only not valid yet: no start, and no latch, so the
  // drive starts once the index has passed, as any board does when commands arrive.
  if (board::kEncoderIndexRequired && !index_seen_) board_faults |= pr::kFaultSensorNotReady;

  (void)app_.fast_step(s, board_faults, now_us, outbox_, duties_);
  apply(duties_);
  app::TelemetrySnapshot t{};
  if (app_.take_telemetry(t)) {
    if (!telemetry_full_.load(std::memory_order_acquire)) {
      telemetry_ = t;
      telemetry_full_.store(true, std::memory_order_release);
    } else {
      ++telemetry_dropped_;
    }
  }
  if ((word(r_.tim1 + tim::kSr) & tim::kSrUif) != 0u) ++stats_.late_updates;
}

}  // namespace fuelpump::targets::stm32g4
