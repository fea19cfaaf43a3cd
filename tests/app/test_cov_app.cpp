// The application's gate and reactions on the inputs the closed-loop tests never
// give it (test_cov_*: each branch with the behaviour it pins):
//   - limits beyond the signal ranges (or NaN) are taken as the range
//     (sensor_check.hpp normalized()): no sample outside the range passes, no
//     overcurrent trip above the full scale;
//   - duties that are not numbers (a drive configured with a zero inductance)
//     never reach the board: output fault, PWM off, latched until fault_reset;
//   - the fixed core's configure() counts every constant that does not fit its
//     Q format, and the application's fixed drive never hands out a duty
//     outside [0, 1] even then.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "engine_link.hpp"
#include "fuelpump/app/firmware_app.hpp"
#include "fuelpump_preview_gains_default.hpp"

namespace fa = fuelpump::app;
namespace fc = fuelpump::core;
namespace pr = fuelpump::protocol;
using fuelpump::hal::CanFrame;

namespace {

constexpr double kLpm = 1e-3 / 60.0;
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

fc::SensorInputs<float> quiet_sample() {
  fc::SensorInputs<float> s{};
  s.theta_m_rad = 1.0F;
  s.vdc_V = 270.0F;
  s.flowmeter_m3_s = static_cast<float>(20.0 * kLpm);
  return s;
}

}  // namespace

// ---- sensor_check.hpp: limits outside the signal ranges ------------------------------

TEST(CovGateLimits, AnOvercurrentTripAboveTheFullScaleIsTheFullScale) {
  fa::SensorLimits lim;
  lim.overcurrent_trip_A = 1000.0F;  // above the 500 A full scale
  const fa::SensorLimits n = fa::normalized(lim);
  EXPECT_EQ(n.overcurrent_trip_A, lim.current_full_scale_A);
  fc::SensorInputs<float> s = quiet_sample();
  s.i_phase_A[2] = 499.0F;  // inside the signal range, below the (clamped) trip
  EXPECT_EQ(fa::check_sensor(s, lim), 0U);
  s.i_phase_A[2] = -501.0F;  // outside the signal range: the sensor, not an overcurrent
  EXPECT_EQ(fa::check_sensor(s, lim), std::uint32_t{pr::kFaultSensorInvalid});
  s.i_phase_A[2] = kNaN;
  EXPECT_EQ(fa::check_sensor(s, lim), std::uint32_t{pr::kFaultSensorInvalid});
}

TEST(CovGateLimits, NaNLimitsAreTheSignalRange) {
  fa::SensorLimits lim;
  lim.overcurrent_trip_A = kNaN;
  lim.vdc_min_V = kNaN;
  lim.vdc_max_V = kNaN;
  const fa::SensorLimits n = fa::normalized(lim);
  EXPECT_EQ(n.overcurrent_trip_A, lim.current_full_scale_A);
  EXPECT_EQ(n.vdc_min_V, -lim.vdc_full_scale_V);
  EXPECT_EQ(n.vdc_max_V, lim.vdc_full_scale_V);
  fc::SensorInputs<float> s = quiet_sample();
  s.vdc_V = 999.0F;  // inside the widened band
  EXPECT_EQ(fa::check_sensor(s, lim), 0U);
  s.vdc_V = -999.0F;
  EXPECT_EQ(fa::check_sensor(s, lim), 0U);
  s.vdc_V = 1001.0F;  // outside the signal range
  EXPECT_EQ(fa::check_sensor(s, lim), std::uint32_t{pr::kFaultSensorInvalid});
  s.vdc_V = kNaN;
  EXPECT_EQ(fa::check_sensor(s, lim), std::uint32_t{pr::kFaultSensorInvalid});
}

TEST(CovGateLimits, ABusBandWiderThanTheSignalRangeIsCutToIt) {
  fa::SensorLimits lim;
  lim.vdc_min_V = -5000.0F;
  lim.vdc_max_V = 5000.0F;
  const fa::SensorLimits n = fa::normalized(lim);
  EXPECT_EQ(n.vdc_min_V, -lim.vdc_full_scale_V);
  EXPECT_EQ(n.vdc_max_V, lim.vdc_full_scale_V);
  fc::SensorInputs<float> s = quiet_sample();
  s.vdc_V = -1000.5F;
  EXPECT_EQ(fa::check_sensor(s, lim), std::uint32_t{pr::kFaultSensorInvalid});
  s.vdc_V = 1000.5F;
  EXPECT_EQ(fa::check_sensor(s, lim), std::uint32_t{pr::kFaultSensorInvalid});
  // limits inside the range are kept as they are
  const fa::SensorLimits d = fa::normalized(fa::SensorLimits{});
  EXPECT_EQ(d.overcurrent_trip_A, fa::SensorLimits{}.overcurrent_trip_A);
  EXPECT_EQ(d.vdc_min_V, fa::SensorLimits{}.vdc_min_V);
  EXPECT_EQ(d.vdc_max_V, fa::SensorLimits{}.vdc_max_V);
}

TEST(CovGateLimits, AFlowmeterOutsideItsRangeIsAFlowmeterFaultOnly) {
  fc::SensorInputs<float> s = quiet_sample();
  const fa::SensorLimits lim;
  s.flowmeter_m3_s = -0.011F;  // beyond -full scale: the sign does not hide it
  EXPECT_EQ(fa::check_sensor(s, lim), std::uint32_t{pr::kFaultFlowmeter});
  s.flowmeter_m3_s = kNaN;
  EXPECT_EQ(fa::check_sensor(s, lim), std::uint32_t{pr::kFaultFlowmeter});
  s.flowmeter_m3_s = lim.flowmeter_full_scale_m3_s;  // the full scale itself is inside
  EXPECT_EQ(fa::check_sensor(s, lim), 0U);
}

TEST(CovGateLimits, MinusZeroAndOneAreValidDutiesNegativeOnesAreNot) {
  fc::DriveOutput<float> o{};
  for (float& d : o.duty) d = 1.0F;
  o.duty[0] = -0.0F;
  EXPECT_TRUE(fa::duties_valid(o));
  o.duty[4] = -1e-30F;
  EXPECT_FALSE(fa::duties_valid(o));
  o.duty[4] = std::numeric_limits<float>::infinity();
  EXPECT_FALSE(fa::duties_valid(o));
}

// ---- the application on a misconfigured drive ------------------------------------------

namespace {

struct Board final : fa::Outbox {
  std::vector<CanFrame> sent;
  void send(const CanFrame& f) override { sent.push_back(f); }
};

class CovApp : public ::testing::Test {
 protected:
  void configure(fa::Arith arith, float inductance_H) {
    fa::AppConfig c;
    c.drive.preview = fc::generated::kPreviewGainsDefault;
    c.drive.motor.L_H = inductance_H;
    c.arith = arith;
    app.configure(c);
  }
  void fuel(double lpm, std::uint64_t t) { app.on_command(commands.fuel_lpm(lpm), t); }
  void control(bool enable, std::uint64_t t, bool fault_reset = false) {
    app.on_command(commands.control(enable, false, fault_reset), t);
  }
  bool step(std::uint64_t t) {
    fc::SensorInputs<float> s = quiet_sample();
    s.i_phase_A[0] = 2.0F;
    s.i_phase_A[1] = -1.0F;
    s.i_phase_A[2] = -1.0F;
    return app.fast_step(s, 0U, t, board, duties);
  }
  fa::FirmwareApp app;
  Board board;
  fa::DutyCommand duties{};
  fuelpump::hil::EngineCommands commands;
};

}  // namespace

TEST_F(CovApp, NaNDutiesOfAZeroInductanceDriveNeverReachTheBoard) {
  configure(fa::Arith::kFloat, 0.0F);  // 1/L = inf: the float core's duties are NaN
  control(true, 0);
  fuel(20.0, 0);
  for (float& d : duties.duty) d = kNaN;  // whatever the board held before
  duties.enable = true;
  EXPECT_FALSE(step(50));
  EXPECT_FALSE(app.last_step_ran());
  EXPECT_FALSE(duties.enable);
  for (float d : duties.duty) EXPECT_EQ(d, 0.5F);
  EXPECT_EQ(app.state(), pr::DriveState::kSafeStop);
  EXPECT_NE(app.fault_flags() & pr::kFaultOutputInvalid, 0U);
  EXPECT_EQ(app.counters().output_faults, 1U);
  EXPECT_EQ(app.counters().steps, 0U);
  // latched: fresh commands do not start it again ...
  control(true, 100);
  fuel(20.0, 100);
  EXPECT_FALSE(app.ready_to_start());
  EXPECT_FALSE(step(150));
  EXPECT_EQ(app.counters().output_faults, 1U);  // ... nor step the drive
  // ... until DriveControl.fault_reset: then it starts, and stops on the same fault again
  control(true, 200, true);
  fuel(20.0, 200);
  EXPECT_TRUE(app.ready_to_start());
  EXPECT_FALSE(step(250));
  EXPECT_EQ(app.counters().output_faults, 2U);
  EXPECT_FALSE(duties.enable);
}

TEST_F(CovApp, TheFixedCoreCountsConstantsThatDoNotFitAndItsDutiesStayInRange) {
  configure(fa::Arith::kFixed, 0.0F);  // 1/L beyond every Q format: saturated constants
  control(true, 0);
  fuel(20.0, 0);
  // the first step configures the drive (start); its configuration counter names the misfit
  const bool ran = step(50);
  EXPECT_GT(app.drive().fixed_drive().fixed().counters().config.total(), 0U);
  EXPECT_GT(app.drive().fixed_drive().fixed().counters().config.saturated, 0U);
  // whatever the integer core did with it, a duty that reached the board is in [0, 1]
  if (ran) {
    EXPECT_TRUE(duties.enable);
    for (float d : duties.duty) EXPECT_TRUE(d >= 0.0F && d <= 1.0F) << d;
  } else {
    EXPECT_FALSE(duties.enable);
  }
}

// ---- fault_monitor.hpp: configure() with zero counts -------------------------------------

// A slow divider of 0 is taken as 1 (every sample a slow tick) and periods of 0
// as one slow tick: no division by zero, and the slow checks judge from the
// second tick on (the first records the history).
TEST(CovFaultMonitorConfigure, ZeroDividerAndPeriodsAreOneTick) {
  fa::FaultMonitorLimits lim;
  lim.angle_frozen_periods = 0;
  lim.flow_stuck_periods = 0;
  lim.flow_implausible_periods = 0;
  lim.flow_filter_periods = 0;
  fa::FaultMonitor mon;
  mon.configure(lim, 0U);
  const fc::FlowToSpeed<float> map{fc::PumpModel<float>{}};
  fc::SensorInputs<float> s = quiet_sample();
  const float omega = map.speed_rad_s(s.flowmeter_m3_s);
  mon.restart(s);
  EXPECT_EQ(mon.check(s, omega, omega), 0U);  // history only
  EXPECT_EQ(mon.check_slow(s, omega, omega, map), 0U);  // the first slow tick: history only
  EXPECT_FALSE(mon.flowmeter_failed());
  // the same angle and the same flow at the next tick, at speed: frozen and stuck at once
  EXPECT_EQ(mon.check(s, omega, omega) & pr::kFaultAngleSensor, 0U);
  EXPECT_NE(mon.check_slow(s, omega, omega, map) & pr::kFaultAngleSensor, 0U);
  EXPECT_TRUE(mon.flowmeter_failed());
  // at rest a frozen angle is not judged; 20 L/min metered with the rotor at rest is
  // implausible from the second tick on (one tick of persistence)
  fa::FaultMonitor rest;
  rest.configure(lim, 0U);
  rest.restart(s);
  EXPECT_EQ(rest.check(s, 0.0F, 0.0F), 0U);
  EXPECT_EQ(rest.check_slow(s, 0.0F, 0.0F, map), 0U);
  EXPECT_FALSE(rest.flowmeter_failed());
  for (int k = 0; k < 5; ++k) EXPECT_EQ(rest.check_slow(s, 0.0F, 0.0F, map) & pr::kFaultAngleSensor, 0U);
  EXPECT_TRUE(rest.flowmeter_failed());
}
