#include "stm32g4_control.hpp"

#include "fuelpump/core/drive.hpp"
#include "stm32g4_adc.hpp"
#include "stm32g4_board_config.hpp"
#include "stm32g4_command.hpp"
#include "stm32g4_drive_setup.hpp"
#include "stm32g4_encoder.hpp"
#include "stm32g4_iwdg.hpp"
#include "stm32g4_mmio.hpp"
#include "stm32g4_pwm.hpp"
#include "stm32g4_supervisor.hpp"

namespace fuelpump::targets::stm32g4 {
namespace {

namespace fc = fuelpump::core;

static_assert(fc::kPhases == 6, "two three-phase sets");
// The control core's period must be the PWM period: 2 ARR / f_timer = 50 us.
static_assert(2u * kPwmConfig.tim1.arr * board::kPwm_Hz == board::kTimerClock_Hz, "PWM period");

constexpr SupervisorLimits kLimits{board::kCommandTimeout_periods, board::kVbusMin_V, board::kVbusMax_V};
// Current-sensor offsets must be within +-5 % of full scale of mid-scale (+-205 counts).
constexpr float kOffsetTolerance_counts = 0.05f * static_cast<float>(1u << board::kAdcBits);

fc::Drive<float> g_drive;
float g_standstill_flow_m3_s = 0.0f;
OffsetCalibration<6> g_offsets(board::kOffsetCalibrationSamples, kCurrentScale.nominal_offset_counts,
                               kOffsetTolerance_counts);
float g_offset_counts[6] = {};
bool g_drive_started = false;   // reset_steady() done once after calibration
bool g_running = false;
std::uint32_t g_last_command_updates = 0u;
std::uint32_t g_command_age_periods = 0xFFFF'FFFFu;
volatile std::uint32_t g_main_loop_passes = 0u;
std::uint32_t g_seen_main_loop_passes = 0u;
std::uint32_t g_periods_since_main_loop = 0u;
volatile FastLoopStats g_stats{};

void add_to(volatile std::uint32_t& counter) { counter = counter + 1u; }

void go_safe() {
  pwm_force_outputs_off();
  g_running = false;
}

void fast_loop(std::uint32_t entry_cycles) {
  bool adc2_done = false;
  if (!adc_take_end_of_sequence(adc2_done)) {
    add_to(g_stats.spurious);
    return;
  }
  (void)pwm_take_update_flag();  // the flag of the previous valley; set again below = late

  AdcSample raw{};
  adc_read(raw);
  const EncoderReading enc = encoder_read();
  add_to(g_stats.periods);
  std::uint32_t faults = g_stats.faults;
  if (!adc2_done) {
    add_to(g_stats.adc_pair_errors);
    faults |= kFaultAdcPair;
  }

  const float vdc_measured_V = static_cast<float>(raw.vbus) * kBusVoltsPerCount;
  fc::SensorInputs<float> s{};
  // The core divides by vdc; below the running minimum (bus not charged) it gets the
  // minimum instead, so its state stays finite while it steps disabled. Running
  // requires the measured value to be above the minimum anyway.
  s.vdc_V = vdc_measured_V > board::kVbusMin_V ? vdc_measured_V : board::kVbusMin_V;
  s.theta_m_rad = encoder_angle_rad(enc.count, kEncoderCountsPerTurn, board::kEncoderIndexOffset_rad);
  s.flowmeter_m3_s = 0.0f;  // no flowmeter input on this board (the core does not read it)

  bool slow_tick = false;
  std::uint32_t ccr[6] = {kPwmConfig.tim1.ccr_initial, kPwmConfig.tim1.ccr_initial, kPwmConfig.tim1.ccr_initial,
                          kPwmConfig.tim8.ccr_initial, kPwmConfig.tim8.ccr_initial, kPwmConfig.tim8.ccr_initial};

  if (!g_offsets.done()) {
    // PWM off: no phase current flows, the readings are the amplifier offsets.
    g_stats.state = static_cast<std::uint32_t>(DriveState::kCalibrating);
    if (g_offsets.add(raw.current)) {
      for (std::uint32_t k = 0; k < 6u; ++k) g_offset_counts[k] = g_offsets.offset(k);
      if (!g_offsets.valid()) faults |= kFaultOffsetRange;
    }
  } else {
    for (std::uint32_t k = 0; k < 6u; ++k) {
      s.i_phase_A[k] = counts_to_amps(raw.current[k], g_offset_counts[k], kCurrentScale);
    }
    faults |= sample_faults(s.i_phase_A, vdc_measured_V, board::kSoftwareOvercurrent_A, board::kVbusMax_V);
    if (!g_drive_started) {
      g_drive.reset_steady(g_standstill_flow_m3_s, s);
      g_drive_started = true;
    }

    const DriveRequest request = command_snapshot();
    if (request.updates != g_last_command_updates) {
      g_last_command_updates = request.updates;
      g_command_age_periods = 0u;
    } else if (g_command_age_periods != 0xFFFF'FFFFu) {
      ++g_command_age_periods;
    }
    const SupervisorInputs in{request.valid, request.enable, g_command_age_periods, true, enc.index_seen,
                              vdc_measured_V, faults};
    const bool allowed = run_allowed(in, kLimits);
    bool arm_now = false;
    if (allowed && !g_running) {
      g_drive.reset_steady(g_standstill_flow_m3_s, s);  // armed from standstill
      g_running = true;
      arm_now = true;
      add_to(g_stats.arm_count);
    } else if (!allowed && g_running) {
      go_safe();
    }

    const fc::DriveCommand<float> cmd{request.flow_at_horizon_m3_s, g_running};
    fc::DriveOutput<float> out{};
    g_drive.step(s, cmd, out);
    slow_tick = g_drive.telemetry().slow_tick;
    if (g_running) {
      for (std::uint32_t k = 0; k < 6u; ++k) {
        const Ccr c = duty_to_ccr(out.duty[k], kPwmConfig.tim1.arr, kCcrMin, kCcrMax);
        if (!(out.duty[k] == out.duty[k])) faults |= kFaultNonFiniteDuty;
        ccr[k] = c.value;
      }
    }
    if (faults == kFaultNone && arm_now) {
      pwm_write_ccr(ccr);
      pwm_enable_outputs();  // the new CCRs load at the next valley; until then 50 %
    }
    g_stats.state = static_cast<std::uint32_t>(g_running ? DriveState::kRunning : DriveState::kSafe);
  }

  if (faults != kFaultNone) {
    go_safe();
    for (std::uint32_t& c : ccr) c = kPwmConfig.tim1.ccr_initial;
  }
  pwm_write_ccr(ccr);
  if (pwm_take_update_flag()) add_to(g_stats.late_updates);

  // Overrun: the next sequence has completed, or the time since entry reaches the point
  // where it must have been triggered.
  const std::uint32_t cycles = cycle_count() - entry_cycles;
  const bool overrun = adc_end_of_sequence_pending() || cycles >= kFastLoopBudgetCycles;
  if (overrun) {
    add_to(g_stats.overruns);
    faults |= kFaultOverrun;
    go_safe();
  }
  g_stats.faults = faults;
  if (faults != kFaultNone) g_stats.state = static_cast<std::uint32_t>(DriveState::kSafe);

  const std::uint32_t passes = g_main_loop_passes;
  if (passes != g_seen_main_loop_passes) {
    g_seen_main_loop_passes = passes;
    g_periods_since_main_loop = 0u;
  } else {
    ++g_periods_since_main_loop;
  }
  if (watchdog_refresh_allowed(overrun, g_periods_since_main_loop, board::kMainLoopStall_periods)) {
    iwdg_refresh();
    add_to(g_stats.watchdog_refreshes);
  }

  g_stats.last_cycles = cycles;
  if (cycles > g_stats.max_cycles) g_stats.max_cycles = cycles;
  if (slow_tick && cycles > g_stats.max_cycles_slow_tick) g_stats.max_cycles_slow_tick = cycles;
}

}  // namespace

DriverStatus control_init() {
  g_drive.configure(make_drive_config());
  g_standstill_flow_m3_s = standstill_flow_m3_s(g_drive.config().pump);
  g_stats.state = static_cast<std::uint32_t>(DriveState::kCalibrating);
  return DriverStatus::kReady;
}

void control_main_loop_pass() { g_main_loop_passes = g_main_loop_passes + 1u; }

void control_latch_fault(std::uint32_t fault) {
  const std::uint32_t primask = cortex_m4::irq_save_and_disable();
  pwm_force_outputs_off();
  g_running = false;
  g_stats.faults = g_stats.faults | fault;
  g_stats.state = static_cast<std::uint32_t>(DriveState::kSafe);
  cortex_m4::irq_restore(primask);
}

const volatile FastLoopStats& fast_loop_stats() { return g_stats; }

}  // namespace fuelpump::targets::stm32g4

extern "C" void ADC1_2_IRQHandler(void) {
  namespace g4 = fuelpump::targets::stm32g4;
  g4::fast_loop(g4::cycle_count());
}

// Break: the hardware has already cleared MOE (outputs idle) when this runs; latch the
// fault so software does not set MOE again. BIF is cleared (rc_w0); it sets again as
// long as the break input stays active.
extern "C" void TIM1_BRK_TIM15_IRQHandler(void) {
  namespace g4 = fuelpump::targets::stm32g4;
  g4::reg32(g4::tim::kTim1Base + g4::tim::kSr) = ~(g4::tim::kSrBif | g4::tim::kSrB2if | g4::tim::kSrSbif);
  g4::control_latch_fault(g4::kFaultBreakTim1);
}

extern "C" void TIM8_BRK_IRQHandler(void) {
  namespace g4 = fuelpump::targets::stm32g4;
  g4::reg32(g4::tim::kTim8Base + g4::tim::kSr) = ~(g4::tim::kSrBif | g4::tim::kSrB2if | g4::tim::kSrSbif);
  g4::control_latch_fault(g4::kFaultBreakTim8);
}
