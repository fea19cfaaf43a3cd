#include "fuelpump/app/firmware_app.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "fcc_link.hpp"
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
  CanFrame fuel(double lpm) {
    CanFrame f{};
    pr::encode(fuelpump::hil::fuel_command_for(lpm * kLpm, 2e-3), fuel_counter, f);
    fuel_counter = pr::next_alive_counter(fuel_counter);
    return f;
  }
  CanFrame control(bool enable, bool lockstep) {
    pr::DriveControl d{};
    d.enable = enable;
    d.controller = pr::Controller::kPasmc;
    d.lockstep = lockstep;
    CanFrame f{};
    pr::encode(d, control_counter, f);
    control_counter = pr::next_alive_counter(control_counter);
    return f;
  }
  fa::FirmwareApp app;
  Capture out;
  std::uint8_t fuel_counter = 0;
  std::uint8_t control_counter = 0;
};

}  // namespace

TEST_F(App, StandbyHoldsSensorFramesUntilEnabled) {
  EXPECT_FALSE(app.on_frame(sensor(0), 0, out));
  EXPECT_EQ(app.state(), pr::DriveState::kStandby);
  EXPECT_TRUE(out.pwm().empty());  // no answer: a lockstep plant waits
}

TEST_F(App, RealTimeStartsOnTheNextSensorFrame) {
  app.on_frame(control(true, false), 0, out);
  app.on_frame(fuel(20.0), 10, out);
  EXPECT_TRUE(app.on_frame(sensor(0), 50, out));
  EXPECT_EQ(app.state(), pr::DriveState::kRunning);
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
  ASSERT_EQ(app.state(), pr::DriveState::kRunning);
  // DriveControl keeps coming, FuelCommand stops: 50 ms later the drive stops
  app.on_frame(control(true, false), 40000, out);
  app.on_frame(sensor(1), 60000, out);
  EXPECT_EQ(app.state(), pr::DriveState::kSafeStop);
  EXPECT_NE(app.fault_flags() & pr::kFaultFuelCommandTimeout, 0U);
  EXPECT_FALSE(out.pwm().back().enable);  // PWM disabled at once
  // fresh commands: the drive restarts on the next frame
  app.on_frame(control(true, false), 70000, out);
  app.on_frame(fuel(20.0), 70010, out);
  EXPECT_TRUE(app.on_frame(sensor(2), 70050, out));
  EXPECT_EQ(app.state(), pr::DriveState::kRunning);
  EXPECT_EQ(app.counters().recoveries, 1U);
  EXPECT_TRUE(out.pwm().back().enable);
}

TEST_F(App, SilentIoLinkIsASafeStop) {
  app.on_frame(control(true, false), 0, out);
  app.on_frame(fuel(20.0), 0, out);
  app.on_frame(sensor(0), 100, out);
  app.poll(100 + 19000, out);
  EXPECT_EQ(app.state(), pr::DriveState::kRunning);
  app.poll(100 + 21000, out);
  EXPECT_EQ(app.state(), pr::DriveState::kSafeStop);
  EXPECT_NE(app.fault_flags() & pr::kFaultSensorFrameLost, 0U);
}

TEST_F(App, CorruptedCommandIsRejectedNotApplied) {
  app.on_frame(control(true, false), 0, out);
  CanFrame bad = fuel(50.0);
  bad.data[3] ^= 0x10U;  // a flipped bit in the flow: the CRC no longer matches
  app.on_frame(bad, 10, out);
  EXPECT_EQ(app.commands().rejects().of(pr::RxStatus::kBadCrc), 1U);
  EXPECT_FALSE(app.on_frame(sensor(0), 50, out));  // no valid FuelCommand: still standby
  EXPECT_EQ(app.state(), pr::DriveState::kStandby);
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
  EXPECT_EQ(app.state(), pr::DriveState::kSafeStop);
  EXPECT_NE(app.fault_flags() & pr::kFaultOverCurrent, 0U);
  EXPECT_FALSE(out.pwm().back().enable);
  // valid commands again, but the trip is latched
  app.on_frame(control(true, false), 200, out);
  app.on_frame(fuel(20.0), 210, out);
  EXPECT_FALSE(app.on_frame(sensor(2), 250, out));
  EXPECT_NE(app.state(), pr::DriveState::kRunning);
  // fault reset
  pr::DriveControl d{};
  d.enable = true;
  d.controller = pr::Controller::kPasmc;
  d.fault_reset = true;
  CanFrame f{};
  pr::encode(d, control_counter, f);
  control_counter = pr::next_alive_counter(control_counter);
  app.on_frame(f, 300, out);
  app.on_frame(fuel(20.0), 310, out);
  EXPECT_TRUE(app.on_frame(sensor(3), 350, out));
  EXPECT_EQ(app.state(), pr::DriveState::kRunning);
}
