#include "fuelpump/app/hil_io_link.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <vector>

#include "engine_link.hpp"
#include "fuelpump_preview_gains_default.hpp"

namespace fa = fuelpump::app;
namespace pr = fuelpump::protocol;
using fuelpump::hal::CanFrame;

namespace {

struct Capture final : fa::Outbox {
  std::vector<CanFrame> frames;
  void send(const CanFrame& f) override { frames.push_back(f); }
  std::vector<pr::PwmCommand> pwm() const {
    std::vector<pr::PwmCommand> out;
    for (const CanFrame& f : frames) {
      pr::PwmCommand p{};
      if (f.id == pr::kIdPwmCommand && pr::decode(f, p) == pr::RxStatus::kOk) out.push_back(p);
    }
    return out;
  }
};

constexpr double kLpm = 1e-3 / 60.0;

class App : public ::testing::Test {
 protected:
  void SetUp() override {
    fa::AppConfig c;
    c.drive.preview = fuelpump::core::generated::kPreviewGainsDefault;
    app.configure(c);
  }
  CanFrame sensor(std::uint32_t k) {
    pr::SensorFrame s{};
    s.frame_counter = k;
    s.time_ns = static_cast<std::uint64_t>(k) * 50000U;
    s.i_phase_A[0] = 2.0F;  // a little q current at theta = 0 is d current: any plausible sample does
    s.theta_m_rad = 0.001F * static_cast<float>(k);
    s.vdc_V = 270.0F;
    s.flowmeter_m3_s = static_cast<float>(20.0 * kLpm);
    CanFrame f{};
    pr::encode(s, f);
    return f;
  }
  CanFrame sensor_with_current(std::uint32_t k, float i_a1) {
    CanFrame f = sensor(k);
    pr::SensorFrame s{};
    pr::decode(f, s);
    s.i_phase_A[0] = i_a1;
    pr::encode(s, f);
    return f;
  }
  CanFrame fuel(double lpm) { return commands.fuel_lpm(lpm); }
  CanFrame control(bool enable, bool lockstep) { return commands.control(enable, lockstep); }
  fa::HilIoLink app;  // the application behind the HIL I/O link of the Linux and QEMU boards
  Capture out;
  fuelpump::hil::EngineCommands commands;
};

}  // namespace

TEST_F(App, StandbyHoldsSensorFramesUntilEnabled) {
  EXPECT_FALSE(app.on_frame(sensor(0), 0, out));
  EXPECT_EQ(app.app().state(), pr::DriveState::kStandby);
  EXPECT_TRUE(out.pwm().empty());  // no answer: a lockstep plant waits
}

TEST_F(App, RealTimeStartsOnTheNextSensorFrame) {
  app.on_frame(control(true, false), 0, out);
  app.on_frame(fuel(20.0), 10, out);
  EXPECT_TRUE(app.on_frame(sensor(0), 50, out));
  EXPECT_EQ(app.app().state(), pr::DriveState::kRunning);
  ASSERT_EQ(out.pwm().size(), 1U);
  EXPECT_TRUE(out.pwm()[0].enable);
  EXPECT_EQ(out.pwm()[0].sensor_counter, 0U);
}

TEST_F(App, LockstepAnswersTheHeldFrameWhenItsCommandArrives) {
  app.on_frame(control(true, true), 0, out);
  EXPECT_FALSE(app.on_frame(sensor(0), 0, out));  // no FuelCommand yet: held
  EXPECT_TRUE(out.pwm().empty());
  EXPECT_TRUE(app.on_frame(fuel(20.0), 0, out));  // now frame 0 steps
  ASSERT_EQ(out.pwm().size(), 1U);
  EXPECT_EQ(out.pwm()[0].sensor_counter, 0U);
}

TEST_F(App, LockstepSlowTickWaitsForItsFuelCommand) {
  app.on_frame(control(true, true), 0, out);
  app.on_frame(fuel(20.0), 0, out);
  for (std::uint32_t k = 0; k < 9; ++k) EXPECT_TRUE(app.on_frame(sensor(k), 0, out)) << k;
  EXPECT_FALSE(app.on_frame(sensor(9), 0, out));  // the 10th step runs the slow loop: held
  EXPECT_EQ(out.pwm().size(), 9U);
  EXPECT_TRUE(app.on_frame(fuel(35.0), 0, out));
  EXPECT_EQ(out.pwm().size(), 10U);
  EXPECT_EQ(out.pwm().back().sensor_counter, 9U);
  EXPECT_EQ(app.counters().held_for_command, 1U);  // frame 9 only: frame 0 came after the commands
}

TEST_F(App, FuelCommandTimeoutIsASafeStopThenRecovery) {
  app.on_frame(control(true, false), 0, out);
  app.on_frame(fuel(20.0), 0, out);
  app.on_frame(sensor(0), 100, out);
  ASSERT_EQ(app.app().state(), pr::DriveState::kRunning);
  // DriveControl keeps coming, FuelCommand stops: 50 ms later the drive stops
  app.on_frame(control(true, false), 40000, out);
  app.on_frame(sensor(1), 60000, out);
  EXPECT_EQ(app.app().state(), pr::DriveState::kSafeStop);
  EXPECT_NE(app.app().fault_flags() & pr::kFaultFuelCommandTimeout, 0U);
  EXPECT_FALSE(out.pwm().back().enable);  // PWM disabled at once
  // fresh commands: the drive restarts on the next frame
  app.on_frame(control(true, false), 70000, out);
  app.on_frame(fuel(20.0), 70010, out);
  EXPECT_TRUE(app.on_frame(sensor(2), 70050, out));
  EXPECT_EQ(app.app().state(), pr::DriveState::kRunning);
  EXPECT_EQ(app.app().counters().recoveries, 1U);
  EXPECT_TRUE(out.pwm().back().enable);
}

TEST_F(App, SilentIoLinkIsASafeStop) {
  app.on_frame(control(true, false), 0, out);
  app.on_frame(fuel(20.0), 0, out);
  app.on_frame(sensor(0), 100, out);
  app.poll(100 + 19000, out);
  EXPECT_EQ(app.app().state(), pr::DriveState::kRunning);
  app.poll(100 + 21000, out);
  EXPECT_EQ(app.app().state(), pr::DriveState::kSafeStop);
  EXPECT_NE(app.app().fault_flags() & pr::kFaultSensorFrameLost, 0U);
}

TEST_F(App, CorruptedCommandIsRejectedNotApplied) {
  app.on_frame(control(true, false), 0, out);
  CanFrame bad = fuel(50.0);
  bad.data[3] ^= 0x10U;  // a flipped bit in the flow: the CRC no longer matches
  app.on_frame(bad, 10, out);
  EXPECT_EQ(app.app().commands().rejects().of(pr::RxStatus::kBadCrc), 1U);
  EXPECT_FALSE(app.on_frame(sensor(0), 50, out));  // no valid FuelCommand: still standby
  EXPECT_EQ(app.app().state(), pr::DriveState::kStandby);
}

TEST_F(App, RepeatedSensorFrameIsNeverAnsweredTwice) {
  app.on_frame(control(true, false), 0, out);
  app.on_frame(fuel(20.0), 0, out);
  app.on_frame(sensor(0), 50, out);
  EXPECT_FALSE(app.on_frame(sensor(0), 60, out));
  EXPECT_EQ(out.pwm().size(), 1U);
  EXPECT_EQ(app.counters().sensor_repeated, 1U);
  app.on_frame(sensor(3), 70, out);
  EXPECT_EQ(app.counters().sensor_lost, 1U);
}

TEST_F(App, OvercurrentStopsAndStaysLatchedUntilFaultReset) {
  app.on_frame(control(true, false), 0, out);
  app.on_frame(fuel(20.0), 0, out);
  app.on_frame(sensor(0), 50, out);
  EXPECT_FALSE(app.on_frame(sensor_with_current(1, 95.0F), 100, out));
  EXPECT_EQ(app.app().state(), pr::DriveState::kSafeStop);
  EXPECT_NE(app.app().fault_flags() & pr::kFaultOverCurrent, 0U);
  EXPECT_FALSE(out.pwm().back().enable);
  // valid commands again, but the trip is latched
  app.on_frame(control(true, false), 200, out);
  app.on_frame(fuel(20.0), 210, out);
  EXPECT_FALSE(app.on_frame(sensor(2), 250, out));
  EXPECT_NE(app.app().state(), pr::DriveState::kRunning);
  // fault reset
  app.on_frame(commands.control(true, false, true), 300, out);
  app.on_frame(fuel(20.0), 310, out);
  EXPECT_TRUE(app.on_frame(sensor(3), 350, out));
  EXPECT_EQ(app.app().state(), pr::DriveState::kRunning);
}

// ---- the sensor gate: no sample that is not a number reaches the core ----------------

namespace {

bool any_enabled_pwm_not_finite(const std::vector<pr::PwmCommand>& pwm) {
  for (const pr::PwmCommand& p : pwm) {
    for (float d : p.duty) {
      if (p.enable && !(d >= 0.0F && d <= 1.0F)) return true;
    }
  }
  return false;
}

class Gate : public App {
 protected:
  // Running in real time, then one sample with `change` applied, then good samples.
  void run_with_bad_sample(void (*change)(pr::SensorFrame&)) {
    app.on_frame(control(true, false), 0, out);
    app.on_frame(fuel(20.0), 0, out);
    ASSERT_TRUE(app.on_frame(sensor(0), 50, out));
    CanFrame f = sensor(1);
    pr::SensorFrame s{};
    pr::decode(f, s);
    change(s);
    pr::encode(s, f);
    EXPECT_FALSE(app.on_frame(f, 100, out));
    for (std::uint32_t k = 2; k < 40; ++k) {
      app.on_frame(control(true, false), 100 + 50 * k, out);
      app.on_frame(fuel(20.0), 100 + 50 * k, out);
      app.on_frame(sensor(k), 100 + 50 * k, out);
    }
  }
};

}  // namespace

TEST_F(Gate, NanPhaseCurrentIsASensorFaultWithPwmOff) {
  run_with_bad_sample([](pr::SensorFrame& s) { s.i_phase_A[3] = std::numeric_limits<float>::quiet_NaN(); });
  EXPECT_EQ(app.app().state(), pr::DriveState::kSafeStop);
  EXPECT_NE(app.app().fault_flags() & pr::kFaultSensorInvalid, 0U);
  EXPECT_FALSE(any_enabled_pwm_not_finite(out.pwm()));
  EXPECT_FALSE(out.pwm().back().enable);  // latched: good samples do not restart it
  EXPECT_EQ(app.app().counters().steps, 1U);
}

TEST_F(Gate, NanOrHugeAngleIsASensorFault) {
  run_with_bad_sample([](pr::SensorFrame& s) { s.theta_m_rad = std::numeric_limits<float>::quiet_NaN(); });
  EXPECT_NE(app.app().fault_flags() & pr::kFaultSensorInvalid, 0U);
  EXPECT_FALSE(any_enabled_pwm_not_finite(out.pwm()));
  EXPECT_FALSE(out.pwm().back().enable);
}

TEST_F(Gate, HugeAngleIsASensorFault) {
  run_with_bad_sample([](pr::SensorFrame& s) { s.theta_m_rad = 1e12F; });
  EXPECT_NE(app.app().fault_flags() & pr::kFaultSensorInvalid, 0U);
  EXPECT_FALSE(out.pwm().back().enable);
}

// Fault table: a failed flowmeter degrades (the control law follows the speed
// map, it never read the meter) and raises its flag; the PWM stays on.
TEST_F(Gate, InfiniteFlowmeterIsAFlowmeterFaultAndTheDriveKeepsRunning) {
  app.on_frame(control(true, false), 0, out);
  app.on_frame(fuel(20.0), 0, out);
  app.on_frame(sensor(0), 50, out);
  for (std::uint32_t k = 1; k < 40; ++k) {
    CanFrame f = sensor(k);
    pr::SensorFrame s{};
    pr::decode(f, s);
    s.flowmeter_m3_s = std::numeric_limits<float>::infinity();
    pr::encode(s, f);
    app.on_frame(fuel(20.0), 50 + 50 * k, out);
    app.on_frame(f, 50 + 50 * k, out);
  }
  EXPECT_EQ(app.app().state(), pr::DriveState::kRunning);
  EXPECT_NE(app.app().fault_flags() & pr::kFaultFlowmeter, 0U);
  EXPECT_EQ(app.app().fault_flags() & pr::kFaultSensorInvalid, 0U);
  EXPECT_TRUE(out.pwm().back().enable);
  EXPECT_FALSE(any_enabled_pwm_not_finite(out.pwm()));
}

TEST_F(Gate, ZeroBusVoltageIsUndervoltageAndRecoversWhenTheBusReturns) {
  run_with_bad_sample([](pr::SensorFrame& s) { s.vdc_V = 0.0F; });
  EXPECT_FALSE(any_enabled_pwm_not_finite(out.pwm()));
  EXPECT_EQ(app.app().counters().safe_stops, 1U);
  EXPECT_EQ(app.app().counters().recoveries, 1U);  // not latched: the bus came back, commands kept coming
  EXPECT_EQ(app.app().state(), pr::DriveState::kRunning);
  EXPECT_TRUE(out.pwm().back().enable);
}

TEST_F(Gate, UndervoltageFlagIsRaisedInTelemetry) {
  app.on_frame(control(true, false), 0, out);
  app.on_frame(fuel(20.0), 0, out);
  app.on_frame(sensor(0), 50, out);
  CanFrame f = sensor(1);
  pr::SensorFrame s{};
  pr::decode(f, s);
  s.vdc_V = 0.0F;
  pr::encode(s, f);
  app.on_frame(f, 100, out);
  EXPECT_NE(app.app().fault_flags() & pr::kFaultDcBusUnderVoltage, 0U);
  bool seen = false;
  for (const CanFrame& t : out.frames) {
    pr::TelemetryStatus st{};
    if (t.id == pr::kIdTelemetryStatus && pr::decode(t, st) == pr::RxStatus::kOk) {
      seen = seen || (st.fault_flags & pr::kFaultDcBusUnderVoltage) != 0U;
    }
  }
  EXPECT_TRUE(seen);
}

TEST_F(Gate, OvervoltageIsASafeStop) {
  run_with_bad_sample([](pr::SensorFrame& s) { s.vdc_V = 400.0F; });
  EXPECT_EQ(app.app().counters().safe_stops, 1U);
}

TEST_F(Gate, CheckSensorNamesEachFault) {
  fuelpump::core::SensorInputs<float> s{};
  s.vdc_V = 270.0F;
  s.theta_m_rad = 1.0F;
  const fa::SensorLimits lim;
  EXPECT_EQ(fa::check_sensor(s, lim), 0U);
  s.i_phase_A[5] = -95.0F;
  EXPECT_EQ(fa::check_sensor(s, lim), std::uint32_t{pr::kFaultOverCurrent});
  s.i_phase_A[5] = -600.0F;
  EXPECT_EQ(fa::check_sensor(s, lim), std::uint32_t{pr::kFaultSensorInvalid});
  s.i_phase_A[5] = 0.0F;
  s.vdc_V = 360.0F;
  EXPECT_EQ(fa::check_sensor(s, lim), std::uint32_t{pr::kFaultDcBusOverVoltage});
  s.vdc_V = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(fa::check_sensor(s, lim), std::uint32_t{pr::kFaultSensorInvalid});
  s.vdc_V = 270.0F;
  s.theta_m_rad = -0.1F;
  EXPECT_EQ(fa::check_sensor(s, lim), std::uint32_t{pr::kFaultSensorInvalid});
}

TEST_F(Gate, DutiesOutsideZeroOneAreRefused) {
  fuelpump::core::DriveOutput<float> o{};
  for (float& d : o.duty) d = 0.5F;
  EXPECT_TRUE(fa::duties_valid(o));
  o.duty[2] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(fa::duties_valid(o));
  o.duty[2] = 1.0001F;
  EXPECT_FALSE(fa::duties_valid(o));
}

// ---- one time base for stamping and judging ------------------------------------------

namespace {
const std::uint64_t kBeyondGrace_us = fa::HilLinkConfig{}.lockstep_grace_us + 1000U;
}  // namespace

TEST_F(App, LockstepStartedFromTheWallClockStillTimesOut) {
  // The DriveControl that starts lockstep arrives with the wall clock at the
  // uptime (here 5000 s); then no command comes: the 50 ms E2E timeout must
  // stop the drive within 50 ms of simulated time.
  const std::uint64_t uptime_us = 5'000'000'000ULL;
  app.on_frame(control(true, true), uptime_us, out);
  app.on_frame(fuel(20.0), uptime_us + 10, out);
  std::uint64_t wall = uptime_us + 20;
  std::uint32_t k = 0;
  for (; k < 2000 && app.app().state() != pr::DriveState::kSafeStop; ++k) {
    if (!app.on_frame(sensor(k), wall, out)) {
      wall += kBeyondGrace_us;  // held for its FuelCommand: beyond the lockstep grace
      app.poll(wall, out);
    }
  }
  ASSERT_EQ(app.app().state(), pr::DriveState::kSafeStop);
  EXPECT_LE(k, 1001U + 10U);  // 50 ms of 50 us frames, plus the slow tick that waited
  EXPECT_NE(app.app().fault_flags() & (pr::kFaultFuelCommandTimeout | pr::kFaultDriveControlTimeout), 0U);
  EXPECT_EQ(app.app().fault_flags() & pr::kFaultSensorFrameLost, 0U);
}

TEST_F(App, RealTimeToLockstepSwitchKeepsTheTimeout) {
  app.on_frame(control(true, false), 1'000'000, out);
  app.on_frame(fuel(20.0), 1'000'010, out);
  app.on_frame(sensor(0), 1'000'050, out);
  app.on_frame(control(true, true), 1'000'100, out);  // now lockstep, stamped in the same time base
  std::uint64_t wall = 1'000'200;
  std::uint32_t k = 1;
  for (; k < 3000 && app.app().state() != pr::DriveState::kSafeStop; ++k) {
    if (!app.on_frame(sensor(k), wall, out)) {
      wall += kBeyondGrace_us;
      app.poll(wall, out);
    }
  }
  EXPECT_EQ(app.app().state(), pr::DriveState::kSafeStop);
  EXPECT_LE(k, 1001U + 10U);
}

TEST_F(App, StampFromTheFutureIsStale) {
  pr::CommandReceiver rx;
  rx.process(fuel(20.0), 1000);
  EXPECT_FALSE(rx.fuel_stale(1000));
  EXPECT_FALSE(rx.fuel_stale(1000 + 49'999));
  EXPECT_TRUE(rx.fuel_stale(1000 + 50'000));
  EXPECT_TRUE(rx.fuel_stale(999));  // before the stamp: two time bases were mixed
}

// ---- only valid frames keep the watchdogs alive ----------------------------------------

TEST_F(App, MalformedSensorFramesDoNotFeedTheIoWatchdog) {
  app.on_frame(control(true, false), 0, out);
  app.on_frame(fuel(20.0), 0, out);
  app.on_frame(sensor(0), 100, out);
  CanFrame bad = sensor(1);
  bad.len = 12;  // wrong length for a SensorFrame: rejected
  for (std::uint64_t t = 1000; t < 30000; t += 1000) {
    app.on_frame(bad, t, out);
    app.on_frame(control(true, false), t, out);
    app.on_frame(fuel(20.0), t, out);
    app.poll(t, out);
  }
  EXPECT_GT(app.counters().sensor_rejected, 0U);
  EXPECT_EQ(app.app().state(), pr::DriveState::kSafeStop);
  EXPECT_NE(app.app().fault_flags() & pr::kFaultSensorFrameLost, 0U);
}

TEST_F(App, PollStopsOnStaleCommandsWithoutASensorFrame) {
  app.on_frame(control(true, false), 0, out);
  app.on_frame(fuel(20.0), 0, out);
  app.on_frame(sensor(0), 45'000, out);
  app.poll(49'000, out);
  EXPECT_EQ(app.app().state(), pr::DriveState::kRunning);
  app.poll(55'000, out);  // I/O fresh (10 ms), FuelCommand 55 ms old
  EXPECT_EQ(app.app().state(), pr::DriveState::kSafeStop);
  EXPECT_NE(app.app().fault_flags() & pr::kFaultFuelCommandTimeout, 0U);
  EXPECT_FALSE(out.pwm().back().enable);  // the plant is told at once, not at its next frame
}

// ---- the engine controller gone in lockstep -------------------------------------------

TEST_F(App, LockstepEngineControllerKilledIsACommandTimeoutIn50msOfSimulatedTime) {
  app.on_frame(control(true, true), 0, out);
  app.on_frame(fuel(20.0), 0, out);
  std::uint64_t wall = 0;
  std::uint32_t k = 0;
  // 100 slow periods with their FuelCommands, then the engine controller dies
  for (; k < 1000; ++k) {
    if (!app.on_frame(sensor(k), wall, out)) {
      ASSERT_TRUE(app.on_frame(fuel(20.0), wall, out)) << k;
    }
    if (k % 200 == 199) app.on_frame(control(true, true), wall, out);
  }
  const std::uint64_t last_command_sim_us = 999 * 50;
  ASSERT_EQ(app.app().state(), pr::DriveState::kRunning);
  std::uint64_t stop_sim_us = 0;
  for (; k < 5000 && app.app().state() == pr::DriveState::kRunning; ++k) {
    if (!app.on_frame(sensor(k), wall, out)) {
      wall += kBeyondGrace_us;  // the frame is held: more than the grace passes on the wall clock
      app.poll(wall, out);
    }
    stop_sim_us = std::uint64_t{k} * 50U;
  }
  ASSERT_EQ(app.app().state(), pr::DriveState::kSafeStop);
  EXPECT_LE(stop_sim_us - last_command_sim_us, 50'000U + 100U);
  EXPECT_NE(app.app().fault_flags() & (pr::kFaultFuelCommandTimeout | pr::kFaultDriveControlTimeout), 0U);
  EXPECT_EQ(app.app().fault_flags() & pr::kFaultSensorFrameLost, 0U);
  EXPECT_EQ(app.counters().command_wait_abandoned, 1U);
  EXPECT_FALSE(any_enabled_pwm_not_finite(out.pwm()));
}
