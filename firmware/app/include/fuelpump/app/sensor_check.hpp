#pragma once
// The gate every sensor sample passes before it reaches the control core, and
// every duty before it reaches a PWM unit: finite, inside the signal's range,
// and inside the drive's operating limits. A NaN compares false with every
// limit, so each test is written so that NaN fails it (`!(x <= max)`, not
// `x > max`). No OS, no heap, no libm.
#include <cstdint>
#include <cstring>

#include "fuelpump/core/drive.hpp"
#include "fuelpump/protocol/messages.hpp"

namespace fuelpump::app {

struct SensorLimits {
  // Signal ranges (hal/protocol/fuelpump.dbc, SensorFrame): outside them the
  // sensor, not the machine, is wrong.
  float current_full_scale_A = 500.0F;
  float theta_max_rad = 6.28318548F;       // float32(2 pi): ThetaM is [0, 2 pi)
  float vdc_full_scale_V = 1000.0F;
  float flowmeter_full_scale_m3_s = 0.01F;
  // Operating limits of the drive.
  float overcurrent_trip_A = 90.0F;        // any phase: 1.5x the drive's 60 A limit
  // Beyond the MIL-STD-704F 270 V DC abnormal transient limits (README fault table):
  float vdc_min_V = 180.0F;                // below: undervoltage, safe stop until the bus returns
  float vdc_max_V = 350.0F;                // above: overvoltage, safe stop until the bus returns
  float overspeed_rad_s = 942.477796F;     // 9000 rpm: 1.5x the rated 6000 rpm
};

// A speed given in rpm (the tools' --overspeed-rpm and --set overspeed_rpm) as the
// limit's rad/s: one conversion for every program, so their runs stay bit for bit.
constexpr float rad_s_from_rpm(double rpm) { return static_cast<float>(rpm * (3.14159265358979323846 / 30.0)); }

constexpr bool within(float x, float lo, float hi) { return x >= lo && x <= hi; }  // false for NaN

// The limits in the form the gate's fast path reads (the same verdicts for every
// sample): the overcurrent trip no higher than the current's full scale, the bus
// band [vdc_min, vdc_max] inside the signal range. FirmwareApp::configure keeps them.
inline SensorLimits normalized(const SensorLimits& lim) {
  SensorLimits n = lim;
  if (!(n.overcurrent_trip_A <= n.current_full_scale_A)) n.overcurrent_trip_A = n.current_full_scale_A;
  if (!(n.vdc_min_V >= -n.vdc_full_scale_V)) n.vdc_min_V = -n.vdc_full_scale_V;
  if (!(n.vdc_max_V <= n.vdc_full_scale_V)) n.vdc_max_V = n.vdc_full_scale_V;
  return n;
}

namespace detail {
inline std::uint32_t bits_of(float x) {
  std::uint32_t b;
  std::memcpy(&b, &x, sizeof b);
  return b;
}
constexpr std::uint32_t kAbsMask = 0x7FFFFFFFU;
}  // namespace detail

// check_sensor with limits normalized() gave. The common case costs one
// comparison per signal, on the float's bits where that is cheaper: with the sign
// cleared, the bits of floats are ordered like their magnitudes, and every NaN's
// are above every finite value's; only a value outside is classified further.
inline std::uint32_t check_sensor_normalized(const core::SensorInputs<float>& s, const SensorLimits& n) {
  std::uint32_t faults = 0;
  const std::uint32_t trip_bits = detail::bits_of(n.overcurrent_trip_A);
  for (float i : s.i_phase_A) {
    if ((detail::bits_of(i) & detail::kAbsMask) > trip_bits) {  // rare: beyond the trip, or NaN
      if (within(i, -n.current_full_scale_A, n.current_full_scale_A)) {
        faults |= protocol::kFaultOverCurrent;
      } else {
        faults |= protocol::kFaultSensorInvalid;
      }
    }
  }
  if (!within(s.theta_m_rad, 0.0F, n.theta_max_rad)) faults |= protocol::kFaultSensorInvalid;
  // A flowmeter outside its signal range is a flowmeter fault, not a stop: the
  // drive keeps delivering on the speed map (fault_monitor.hpp, README fault table).
  if ((detail::bits_of(s.flowmeter_m3_s) & detail::kAbsMask) > detail::bits_of(n.flowmeter_full_scale_m3_s)) {
    faults |= protocol::kFaultFlowmeter;
  }
  if (!within(s.vdc_V, n.vdc_min_V, n.vdc_max_V)) {  // rare: outside the band, or NaN
    if (!within(s.vdc_V, -n.vdc_full_scale_V, n.vdc_full_scale_V)) {
      faults |= protocol::kFaultSensorInvalid;
    } else if (s.vdc_V < n.vdc_min_V) {
      faults |= protocol::kFaultDcBusUnderVoltage;
    } else {
      faults |= protocol::kFaultDcBusOverVoltage;
    }
  }
  return faults;
}

// Fault bits (protocol FaultFlag / FaultFlagWide) of one sample; 0 when it may
// reach the core (kFaultFlowmeter alone does not keep it from the core: the
// control law does not read the flowmeter).
inline std::uint32_t check_sensor(const core::SensorInputs<float>& s, const SensorLimits& lim) {
  return check_sensor_normalized(s, normalized(lim));
}

// True when every duty is a number in [0, 1]: the only duties any board may apply.
// On the float's bits (no FPU compare and flag transfer per duty): an IEEE single
// is in [0, 1] exactly when its bits, read unsigned, are at most those of 1.0F
// (+0, the positive numbers up to 1), or it is -0.0F; every NaN and every
// negative number has larger bits. Same verdict as within(d, 0, 1) for every input.
inline bool duties_valid(const core::DriveOutput<float>& out) {
  constexpr std::uint32_t kOneBits = 0x3F800000U;       // 1.0F
  constexpr std::uint32_t kMinusZeroBits = 0x80000000U;  // -0.0F
  std::uint32_t bad = 0;
  for (float d : out.duty) {
    const std::uint32_t b = detail::bits_of(d);
    bad |= static_cast<std::uint32_t>(b > kOneBits) & static_cast<std::uint32_t>(b != kMinusZeroBits);
  }
  return bad == 0U;
}

}  // namespace fuelpump::app
