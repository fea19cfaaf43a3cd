// The one application on a fake board: samples handed to fast_step(), commands
// to on_command(), the clock the board's; every state transition and every
// fault reaction, with no frame of the HIL I/O link in between (the G474 board
// drives the application exactly this way from its ADC interrupt).
#include <gtest/gtest.h>

#include <cmath>

#include <limits>
#include <vector>

#include "engine_link.hpp"
#include "fuelpump/app/firmware_app.hpp"
#include "fuelpump_preview_gains_default.hpp"

namespace fa = fuelpump::app;
namespace pr = fuelpump::protocol;
using fuelpump::hal::CanFrame;

namespace {

constexpr double kLpm = 1e-3 / 60.0;

struct FakeBoard final : fa::Outbox {
  std::vector<CanFrame> sent;
  void send(const CanFrame& f) override { sent.push_back(f); }
  std::vector<pr::TelemetryStatus> statuses() const {
    std::vector<pr::TelemetryStatus> out;
    for (const CanFrame& f : sent) {
      pr::TelemetryStatus st{};
      if (f.id == pr::kIdTelemetryStatus && pr::decode(f, st) == pr::RxStatus::kOk) out.push_back(st);
    }
    return out;
  }
};

class FakeBoardApp : public ::testing::Test {
 protected:
  void SetUp() override {
    fa::AppConfig c;
    c.drive.preview = fuelpump::core::generated::kPreviewGainsDefault;
    app.configure(c);
  }
  // A rotor turning at the speed the 20 L/min demand maps to (the fault
  // monitor judges a frozen angle at speed as an angle-sensor fault).
  fuelpump::core::SensorInputs<float> sample(std::uint64_t t_us = 0) const {
    fuelpump::core::SensorInputs<float> s{};
    s.i_phase_A[0] = 2.0F;
    const double omega = static_cast<double>(
        fuelpump::core::FlowToSpeed<float>(fuelpump::core::PumpModel<float>{}).speed_rad_s(static_cast<float>(20.0 * kLpm)));
    s.theta_m_rad = static_cast<float>(std::fmod(0.5 + omega * static_cast<double>(t_us) * 1e-6, 2.0 * 3.14159265358979));
    s.vdc_V = 270.0F;
    s.flowmeter_m3_s = static_cast<float>(20.0 * kLpm);
    return s;
  }
  void fuel(double lpm, std::uint64_t t) { app.on_command(commands.fuel_lpm(lpm), t); }
  void control(bool enable, std::uint64_t t, bool fault_reset = false) {
    app.on_command(commands.control(enable, false, fault_reset), t);
  }
  bool step(std::uint64_t t, std::uint32_t board_faults = 0) {
    return app.fast_step(sample(t), board_faults, t, board, duties);
  }
  bool step_with(const fuelpump::core::SensorInputs<float>& s, std::uint64_t t) {
    return app.fast_step(s, 0U, t, board, duties);
  }
  void start(std::uint64_t t = 0) {
    control(true, t);
    fuel(20.0, t);
    ASSERT_TRUE(step(t + 50));
  }
  fa::FirmwareApp app;
  FakeBoard board;
  fa::DutyCommand duties{};
  fuelpump::hil::EngineCommands commands;
};

}  // namespace

TEST_F(FakeBoardApp, StandbyGivesDutiesOffUntilCommands) {
  EXPECT_FALSE(step(0));
  EXPECT_EQ(app.state(), pr::DriveState::kStandby);
  EXPECT_FALSE(duties.enable);
  control(true, 10);
  EXPECT_FALSE(step(60));  // DriveControl alone does not start the drive
  fuel(20.0, 70);
  EXPECT_TRUE(step(110));
  EXPECT_EQ(app.state(), pr::DriveState::kRunning);
  EXPECT_TRUE(duties.enable);
  for (float d : duties.duty) EXPECT_TRUE(d >= 0.0F && d <= 1.0F);
}

TEST_F(FakeBoardApp, EnableOffIsASafeStop) {
  start();
  control(false, 100);
  EXPECT_FALSE(step(150));
  EXPECT_EQ(app.state(), pr::DriveState::kSafeStop);
  EXPECT_NE(app.fault_flags() & pr::kFaultDriveControlTimeout, 0U);
  EXPECT_FALSE(duties.enable);
}

TEST_F(FakeBoardApp, CommandTimeoutOnTheBoardClockThenRecovery) {
  start();
  for (std::uint64_t t = 100; t < 49'000; t += 50) {
    if (t % 10'000 < 50) control(true, t);
    ASSERT_TRUE(step(t)) << t;
  }
  EXPECT_FALSE(step(50'100));  // FuelCommand 50 ms old
  EXPECT_EQ(app.state(), pr::DriveState::kSafeStop);
  EXPECT_NE(app.fault_flags() & pr::kFaultFuelCommandTimeout, 0U);
  control(true, 60'000);
  fuel(20.0, 60'010);
  EXPECT_TRUE(step(60'050));
  EXPECT_EQ(app.counters().recoveries, 1U);
}

TEST_F(FakeBoardApp, PollStopsWithoutASample) {
  start();
  EXPECT_FALSE(app.poll(40'000, board));
  EXPECT_TRUE(app.poll(50'001, board));
  EXPECT_EQ(app.state(), pr::DriveState::kSafeStop);
  ASSERT_FALSE(board.statuses().empty());
  EXPECT_EQ(board.statuses().back().state, pr::DriveState::kSafeStop);
  EXPECT_NE(board.statuses().back().fault_flags & pr::kFaultFuelCommandTimeout, 0U);
}

TEST_F(FakeBoardApp, BoardFaultIsALatchedSensorFault) {
  start();
  EXPECT_FALSE(step(100, pr::kFaultSensorInvalid));
  EXPECT_EQ(app.state(), pr::DriveState::kSafeStop);
  control(true, 200);
  fuel(20.0, 210);
  EXPECT_FALSE(step(250));  // latched
  control(true, 300, true);  // fault reset
  fuel(20.0, 310);
  EXPECT_TRUE(step(350));
}

TEST_F(FakeBoardApp, OverspeedEstimateIsALatchedStop) {
  fa::AppConfig c;
  c.drive.preview = fuelpump::core::generated::kPreviewGainsDefault;
  c.limits.overspeed_rad_s = 100.0F;  // below the 20 L/min speed: the first step trips
  app.configure(c);
  control(true, 0);
  fuel(20.0, 0);
  EXPECT_FALSE(step(50));
  EXPECT_NE(app.fault_flags() & pr::kFaultOverSpeed, 0U);
  EXPECT_FALSE(duties.enable);
  control(true, 100);
  fuel(20.0, 100);
  EXPECT_FALSE(step(150));
}

TEST_F(FakeBoardApp, TelemetryEveryPeriodCarriesStateAndFaults) {
  start();
  int snapshots = 0;
  for (std::uint64_t k = 1; k < 400; ++k) {
    if (k % 10 == 0) fuel(20.0, 50 + 50 * k);
    step(50 + 50 * k);
    fa::TelemetrySnapshot t{};
    if (app.take_telemetry(t)) {  // the board's main loop encodes it
      ++snapshots;
      fa::send_telemetry(t, board);
    }
    EXPECT_FALSE(app.take_telemetry(t)) << k;  // once
  }
  EXPECT_EQ(snapshots, 2);  // 400 steps since the start (1 + 399): two telemetry periods of 200
  const std::vector<pr::TelemetryStatus> st = board.statuses();
  ASSERT_GE(st.size(), 1U);
  EXPECT_EQ(st.back().state, pr::DriveState::kRunning);
  EXPECT_EQ(st.back().fault_flags, 0U);
}

TEST_F(FakeBoardApp, RestartReturnsToStandby) {
  start();
  app.restart(board);
  EXPECT_EQ(app.state(), pr::DriveState::kStandby);
  EXPECT_FALSE(step(100));
  control(true, 110);
  fuel(20.0, 120);
  EXPECT_TRUE(step(150));
}

TEST_F(FakeBoardApp, NoInvalidDutyWhateverTheSample) {
  const float bad[] = {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(), -1e30F,
                       1e12F, 0.0F};
  for (int field = 0; field < 9; ++field) {
    for (float v : bad) {
      app = fa::FirmwareApp{};
      SetUp();
      start();
      fuelpump::core::SensorInputs<float> s = sample();
      if (field < 6) s.i_phase_A[field] = v;
      if (field == 6) s.theta_m_rad = v;
      if (field == 7) s.vdc_V = v;
      if (field == 8) s.flowmeter_m3_s = v;
      const bool ran = step_with(s, 100);
      if (field < 6 && v == 0.0F) continue;  // a zero current is a valid sample
      if ((field == 6 || field == 8) && v == 0.0F) continue;  // so are a zero angle and a zero flow
      if (field == 8) {  // a failed flowmeter: degraded, the drive keeps delivering on the speed map
        EXPECT_TRUE(ran) << v;
        EXPECT_NE(app.fault_flags() & pr::kFaultFlowmeter, 0U) << v;
        for (float d : duties.duty) EXPECT_TRUE(d >= 0.0F && d <= 1.0F) << v;
        continue;
      }
      EXPECT_FALSE(ran) << field << " " << v;
      EXPECT_FALSE(duties.enable) << field << " " << v;
      EXPECT_EQ(app.state(), pr::DriveState::kSafeStop) << field << " " << v;
    }
  }
}

TEST_F(FakeBoardApp, SensorNotReadyHoldsTheStartWithoutALatch) {
  control(true, 0);
  fuel(20.0, 0);
  EXPECT_FALSE(step(50, pr::kFaultSensorNotReady));
  EXPECT_NE(app.fault_flags() & pr::kFaultSensorNotReady, 0U);
  EXPECT_TRUE(step(100));  // ready now: the same commands start the drive, no fault reset
  EXPECT_EQ(app.state(), pr::DriveState::kRunning);
}
