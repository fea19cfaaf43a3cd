// The application's fault monitor on a fake board (no plant): each check's
// rule on hand-made samples, the latch and DriveControl.FaultReset, and the
// TelemetryFaults frame.
#include <gtest/gtest.h>

#include <cmath>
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
constexpr double kTwoPi = 6.283185307179586;

struct Board final : fa::Outbox {
  std::vector<CanFrame> sent;
  void send(const CanFrame& f) override { sent.push_back(f); }
  std::vector<pr::TelemetryFaults> faults() const {
    std::vector<pr::TelemetryFaults> out;
    for (const CanFrame& f : sent) {
      pr::TelemetryFaults t{};
      if (f.id == pr::kIdTelemetryFaults && pr::decode(f, t) == pr::RxStatus::kOk) out.push_back(t);
    }
    return out;
  }
};

// A balanced six-phase machine at 35 L/min: 10 A, the rotor turning at the speed
// the demand maps to (so no check fires).
class Monitor : public ::testing::Test {
 protected:
  void SetUp() override {
    fa::AppConfig c;
    c.drive.preview = fc::generated::kPreviewGainsDefault;
    app.configure(c);
    omega = static_cast<double>(fc::FlowToSpeed<float>(fc::PumpModel<float>{}).speed_rad_s(static_cast<float>(35.0 * kLpm)));
  }
  fc::SensorInputs<float> sample(std::uint64_t k) const {
    fc::SensorInputs<float> s{};
    const double theta = std::fmod(omega * 50e-6 * static_cast<double>(k), kTwoPi);
    const double angle[6] = {0.0, 2.0 * kTwoPi / 6.0, 4.0 * kTwoPi / 6.0, kTwoPi / 12.0, 5.0 * kTwoPi / 12.0, 9.0 * kTwoPi / 12.0};
    for (int i = 0; i < 6; ++i) s.i_phase_A[i] = static_cast<float>(10.0 * std::cos(4.0 * theta - angle[i] + 1.2));
    s.theta_m_rad = static_cast<float>(theta);
    s.vdc_V = 270.0F;
    s.flowmeter_m3_s = static_cast<float>(35.0 * kLpm * (1.0 + 1e-4 * std::sin(0.01 * static_cast<double>(k))));
    return s;
  }
  void command(std::uint64_t t, bool reset = false) {
    app.on_command(commands.control(true, false, reset), t);
    app.on_command(commands.fuel_lpm(35.0), t);
  }
  // k0 .. k1 periods, commands every 10 periods; change() alters each sample.
  template <typename F>
  void run(std::uint64_t k0, std::uint64_t k1, F change) {
    for (std::uint64_t k = k0; k < k1; ++k) {
      if (k % 10 == 0) command(50 * k);
      fc::SensorInputs<float> s = sample(k);
      change(s, k);
      app.fast_step(s, 0U, 50 * k, board, duties);
    }
  }
  fa::FirmwareApp app;
  Board board;
  fa::DutyCommand duties{};
  double omega = 0.0;
  fuelpump::hil::EngineCommands commands;
};

auto none = [](fc::SensorInputs<float>&, std::uint64_t) {};
}  // namespace

TEST_F(Monitor, AHealthySampleStreamRaisesNothing) {
  run(0, 2000, none);
  EXPECT_EQ(app.state(), pr::DriveState::kRunning);
  EXPECT_EQ(app.fault_flags(), 0U);
}

TEST_F(Monitor, CurrentSensorOffsetStopsLatchedUntilFaultReset) {
  run(0, 200, none);
  run(200, 260, [](fc::SensorInputs<float>& s, std::uint64_t) { s.i_phase_A[2] += 8.0F; });
  EXPECT_EQ(app.state(), pr::DriveState::kSafeStop);
  EXPECT_NE(app.fault_flags() & pr::kFaultCurrentSensor, 0U);
  run(260, 400, none);  // healthy again, commands keep coming: latched
  EXPECT_EQ(app.state(), pr::DriveState::kSafeStop);
  command(50 * 400, true);  // DriveControl.FaultReset
  run(401, 500, none);
  EXPECT_EQ(app.state(), pr::DriveState::kRunning);
  EXPECT_EQ(app.counters().recoveries, 1U);
  const std::vector<pr::TelemetryFaults> tf = board.faults();
  ASSERT_FALSE(tf.empty());  // sent with the safe stop
  EXPECT_NE(tf.front().fault_flags & pr::kFaultCurrentSensor, 0U);
}

TEST_F(Monitor, AnOffsetBelowTheThresholdIsNotAFault) {
  run(0, 2000, [](fc::SensorInputs<float>& s, std::uint64_t) { s.i_phase_A[2] += 5.0F; });
  EXPECT_EQ(app.fault_flags() & pr::kFaultCurrentSensor, 0U);
}

TEST_F(Monitor, OneAngleGlitchIsNotAFaultFiveAre) {
  run(0, 200, none);
  run(200, 400, [](fc::SensorInputs<float>& s, std::uint64_t k) {
    if (k == 250) s.theta_m_rad = std::fmod(s.theta_m_rad + 1.0F, 6.2831F);
  });
  EXPECT_EQ(app.state(), pr::DriveState::kRunning);
  // a jumping angle: 0.2 rad off on every other sample (noise beyond the 0.05 rad rule)
  run(400, 410, [](fc::SensorInputs<float>& s, std::uint64_t k) {
    if (k % 2 == 0) s.theta_m_rad = std::fmod(s.theta_m_rad + 0.2F, 6.2831F);
  });
  EXPECT_EQ(app.state(), pr::DriveState::kSafeStop);
  EXPECT_NE(app.fault_flags() & pr::kFaultAngleSensor, 0U);
}

TEST_F(Monitor, AnOpenPhaseSwitchesTheDriveToFivePhasesAndTelemetrySaysWhich) {
  run(0, 200, none);
  run(200, 600, [](fc::SensorInputs<float>& s, std::uint64_t) {
    s.i_phase_A[1] = 0.0F;  // b1 open: its set partner carries the rest
    s.i_phase_A[2] = -s.i_phase_A[0];
  });
  EXPECT_EQ(app.state(), pr::DriveState::kRunning);
  EXPECT_EQ(app.drive().open_phase(), 1);
  EXPECT_NE(app.fault_flags() & pr::kFaultOpenPhase, 0U);
  fa::TelemetrySnapshot t{};
  ASSERT_TRUE(app.take_telemetry(t));
  EXPECT_EQ(t.faults.open_phase, 2U);  // 1..6 = a1..c2
  CanFrame f{};
  ASSERT_TRUE(pr::encode(t.faults, f));
  pr::TelemetryFaults back{};
  ASSERT_EQ(pr::decode(f, back), pr::RxStatus::kOk);
  EXPECT_EQ(back.fault_flags, t.faults.fault_flags);
  EXPECT_EQ(back.open_phase, 2U);
}

TEST_F(Monitor, AStuckFlowmeterDegradesAndTheDriveRuns) {
  run(0, 200, none);
  run(200, 500, [](fc::SensorInputs<float>& s, std::uint64_t) { s.flowmeter_m3_s = static_cast<float>(35.0 * kLpm); });
  EXPECT_EQ(app.state(), pr::DriveState::kRunning);
  EXPECT_NE(app.fault_flags() & pr::kFaultFlowmeter, 0U);
  EXPECT_TRUE(duties.enable);
}

TEST_F(Monitor, TheBusTransientIsAWarningOnly) {
  run(0, 200, none);
  run(200, 300, [](fc::SensorInputs<float>& s, std::uint64_t) { s.vdc_V = 210.0F; });
  EXPECT_EQ(app.state(), pr::DriveState::kRunning);
  EXPECT_NE(app.active_faults() & pr::kFaultDcBusTransient, 0U);
  run(300, 320, none);
  EXPECT_EQ(app.active_faults(), 0U);
}
