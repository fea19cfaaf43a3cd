// The HIL I/O link (hil_io_link.hpp) when a command timeout stops the drive in
// lockstep while a SensorFrame is held for its FuelCommand: the held frame is
// answered once, with the PWM off, and a later restart never steps it again as a
// stale sample (a safe stop forgets DriveControl and with it lockstep, so the
// link must decide on the mode it had before the stop).
#include <gtest/gtest.h>

#include <vector>

#include "engine_link.hpp"
#include "fuelpump/app/hil_io_link.hpp"
#include "fuelpump_preview_gains_default.hpp"

namespace fa = fuelpump::app;
namespace pr = fuelpump::protocol;
using fuelpump::hal::CanFrame;

namespace {

struct Capture final : fa::Outbox {
  std::vector<CanFrame> frames;
  void send(const CanFrame& f) override { frames.push_back(f); }
  std::vector<pr::PwmCommand> answers_to(std::uint32_t k) const {
    std::vector<pr::PwmCommand> v;
    for (const CanFrame& f : frames) {
      pr::PwmCommand p{};
      if (f.id == pr::kIdPwmCommand && pr::decode(f, p) == pr::RxStatus::kOk && p.sensor_counter == k) v.push_back(p);
    }
    return v;
  }
};

constexpr double kLpm = 1e-3 / 60.0;

CanFrame sensor(std::uint32_t k) {
  pr::SensorFrame s{};
  s.frame_counter = k;
  s.time_ns = static_cast<std::uint64_t>(k) * 50000U;
  s.i_phase_A[0] = 2.0F;
  s.theta_m_rad = 0.001F * static_cast<float>(k);
  s.vdc_V = 270.0F;
  s.flowmeter_m3_s = static_cast<float>(20.0 * kLpm);
  CanFrame f{};
  pr::encode(s, f);
  return f;
}

}  // namespace

TEST(HilLinkStop, CommandTimeoutWhileAFrameIsHeldAnswersItOnceAndNeverStepsItAgain) {
  fa::AppConfig c;
  c.drive.preview = fuelpump::core::generated::kPreviewGainsDefault;
  fa::HilIoLink link;
  link.configure(c);
  Capture out;
  fuelpump::hil::EngineCommands commands;
  auto fuel = [&]() { return commands.fuel_lpm(20.0); };
  auto control = [&]() { return commands.control(true, true); };
  link.on_frame(control(), 0, out);
  link.on_frame(fuel(), 0, out);
  // 99 steps, each slow period's frame released by its FuelCommand
  for (std::uint32_t k = 0; k < 99; ++k) {
    if (!link.on_frame(sensor(k), 0, out)) {
      ASSERT_TRUE(link.on_frame(fuel(), 0, out)) << k;
    }
  }
  ASSERT_EQ(link.app().state(), pr::DriveState::kRunning);
  // The next step ends a slow period: its frame waits for a FuelCommand. It comes
  // 60 ms of simulated time later (frames lost): the last FuelCommand is stale.
  constexpr std::uint32_t kHeld = 1300;
  ASSERT_FALSE(link.on_frame(sensor(kHeld), 0, out));
  ASSERT_TRUE(out.answers_to(kHeld).empty());  // held: not answered yet
  link.poll(1000, out);                         // the command timeout, well within the wait's grace
  ASSERT_EQ(link.app().state(), pr::DriveState::kSafeStop);
  ASSERT_EQ(out.answers_to(kHeld).size(), 1U);  // the plant is answered now ...
  EXPECT_FALSE(out.answers_to(kHeld)[0].enable);  // ... with the PWM off
  // The engine controller again: the drive may start, but on a new sample only.
  link.on_frame(control(), 2000, out);
  link.on_frame(fuel(), 2000, out);
  EXPECT_EQ(out.answers_to(kHeld).size(), 1U) << "the stale held frame was stepped again";
  EXPECT_EQ(link.app().state(), pr::DriveState::kSafeStop);
  EXPECT_TRUE(link.on_frame(sensor(kHeld + 1), 3000, out));  // the next frame starts the drive
  ASSERT_EQ(out.answers_to(kHeld + 1).size(), 1U);
  EXPECT_TRUE(out.answers_to(kHeld + 1)[0].enable);
}
