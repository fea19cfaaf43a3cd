// The engine controller's FuelCommand (tools/hil_rig/engine_link.hpp): a demand the
// frame cannot carry is refused, never clamped into range (fuelpump-engine stops
// on it with exit status 4).
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "engine_link.hpp"
#include "fuelpump/protocol/codec.hpp"

namespace {

namespace fl = fuelpump::hil;
constexpr double kM3sPerLpm = 1.0e-3 / 60.0;  // 1 L/min in m3/s
constexpr double kHorizon_s = 2e-3;

TEST(EngineLink, DemandInsideTheRangeIsSentAsIs) {
  for (const double lpm : {fl::flow_min_lpm(), 56.0, fl::flow_max_lpm()}) {
    fuelpump::hal::CanFrame f{};
    ASSERT_TRUE(fl::encode_fuel_command(lpm * kM3sPerLpm, kHorizon_s, 0, f)) << lpm;
    fuelpump::protocol::FuelCommand back{};
    fuelpump::protocol::unpack(f, back);
    EXPECT_NEAR(back.flow_lpm, lpm, 1e-3) << lpm;
  }
}

TEST(EngineLink, DemandOutsideTheRangeIsRefused) {
  const double step_lpm = 0.001;  // the signal's resolution
  for (const double lpm : {fl::flow_max_lpm() + 2 * step_lpm, fl::flow_max_lpm() * 2, fl::flow_min_lpm() - 1.0,
                           std::numeric_limits<double>::quiet_NaN()}) {
    fuelpump::hal::CanFrame f{};
    EXPECT_FALSE(fl::encode_fuel_command(lpm * kM3sPerLpm, kHorizon_s, 0, f)) << lpm;
  }
}

TEST(EngineLink, HorizonOutsideTheRangeIsRefused) {
  fuelpump::hal::CanFrame f{};
  EXPECT_FALSE(fl::encode_fuel_command(56.0 * kM3sPerLpm, 0.2, 0, f));  // the field carries 0-100 ms
}

}  // namespace
