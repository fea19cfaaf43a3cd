#pragma once
// Pure decision logic of the fast-loop interrupt (host-tested): when the power stage
// may run, which faults latch, when the watchdog may be refreshed.
#include <cstdint>

namespace fuelpump::targets::stm32g4 {

// Latched faults (bit mask); cleared only by a reset (a fault-clear command is part of
// the command decoding, hal/protocol, not wired yet).
enum Fault : std::uint32_t {
  kFaultNone = 0u,
  kFaultBreakTim1 = 1u << 0,      // hardware break (overcurrent comparator), set 1
  kFaultBreakTim8 = 1u << 1,      // set 2
  kFaultOverrun = 1u << 2,        // fast loop not finished before the next conversion
  kFaultOffsetRange = 1u << 3,    // current-sensor offset outside the tolerance at start-up
  kFaultSoftwareOvercurrent = 1u << 4,
  kFaultOvervoltage = 1u << 5,
  kFaultNonFiniteDuty = 1u << 6,  // a NaN duty from the control core
  kFaultAdcPair = 1u << 7,        // ADC2 had not finished when ADC1 signalled the end
  kFaultPwmStart = 1u << 8,       // update-event parity or start of the timers failed
};

struct SupervisorInputs {
  bool command_valid;          // a decoded, E2E-checked command has arrived
  bool command_enable;
  std::uint32_t command_age_periods;
  bool offsets_ready;
  bool angle_valid;            // encoder index seen (absolute angle known)
  float vdc_V;
  std::uint32_t faults;
};

struct SupervisorLimits {
  std::uint32_t command_timeout_periods;
  float vdc_min_V;
  float vdc_max_V;
};

constexpr bool run_allowed(const SupervisorInputs& in, const SupervisorLimits& lim) {
  return in.faults == kFaultNone && in.offsets_ready && in.angle_valid && in.command_valid &&
         in.command_enable && in.command_age_periods <= lim.command_timeout_periods &&
         in.vdc_V >= lim.vdc_min_V && in.vdc_V <= lim.vdc_max_V;
}

// Faults found in one sample (latched by the caller). Comparisons are written so that a
// NaN measurement trips them.
constexpr std::uint32_t sample_faults(const float (&i_phase_A)[6], float vdc_V, float overcurrent_A,
                                      float vdc_max_V) {
  std::uint32_t f = kFaultNone;
  for (float i : i_phase_A) {
    if (!(i <= overcurrent_A && i >= -overcurrent_A)) f |= kFaultSoftwareOvercurrent;
  }
  if (!(vdc_V <= vdc_max_V)) f |= kFaultOvervoltage;
  return f;
}

// The watchdog is refreshed by a fast-loop pass that finished on time while the main
// loop is alive (it bumps a counter every pass).
constexpr bool watchdog_refresh_allowed(bool overrun_this_period, std::uint32_t periods_since_main_loop_pass,
                                        std::uint32_t main_loop_stall_periods) {
  return !overrun_this_period && periods_since_main_loop_pass <= main_loop_stall_periods;
}

}  // namespace fuelpump::targets::stm32g4
