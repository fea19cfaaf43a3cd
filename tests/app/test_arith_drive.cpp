// The application's fixed-point drive (ArithDrive with Arith::kFixed: the integer
// float boundary, core/fixed_float_bits.hpp, and telemetry converted when read)
// against core::fixed::FixedDriveFloat (the double-based boundary it replaced), fed
// the same samples: duties, enable, every telemetry field, the PASMC telemetry, the
// per-stage counters and the boundary's counter equal bit for bit on every step,
// for every controller. The samples are a turning rotor's phase currents with noise,
// with NaN, +-inf and out-of-range values mixed in (so the boundary counts).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "fuelpump/app/arith_drive.hpp"
#include "fuelpump/core/fixed_drive_float.hpp"
#include "fuelpump_preview_gains_default.hpp"

namespace fa = fuelpump::app;
namespace fc = fuelpump::core;
namespace fx = fuelpump::core::fixed;

namespace {

bool same_bits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

bool same(const fx::SatCounter& a, const fx::SatCounter& b) {
  return a.saturated == b.saturated && a.div_by_zero == b.div_by_zero && a.nan_input == b.nan_input &&
         a.domain == b.domain;
}

bool same(const fx::FixedDriveCounters& a, const fx::FixedDriveCounters& b) {
  return same(a.config, b.config) && same(a.measure, b.measure) && same(a.observer, b.observer) &&
         same(a.delay, b.delay) && same(a.current_loop, b.current_loop) && same(a.xy, b.xy) &&
         same(a.modulator, b.modulator) && same(a.reference, b.reference) && same(a.slow_loop, b.slow_loop);
}

// Every field, in declaration order (floats by their bits).
::testing::AssertionResult same(const fc::DriveTelemetry<float>& a, const fc::DriveTelemetry<float>& b) {
  const float fa_[] = {a.id_A,       a.iq_A,        a.ix_A,           a.iy_A,        a.omega_rad_s,
                       a.accel_rad_s2, a.load_torque_Nm, a.id_ref_A,   a.omega_ref_rad_s, a.shaped_flow_m3_s,
                       a.ud_V,       a.uq_V,        a.ux_V,           a.uy_V,        a.u_demand_V,
                       a.u_limit_V};
  const float fb_[] = {b.id_A,       b.iq_A,        b.ix_A,           b.iy_A,        b.omega_rad_s,
                       b.accel_rad_s2, b.load_torque_Nm, b.id_ref_A,   b.omega_ref_rad_s, b.shaped_flow_m3_s,
                       b.ud_V,       b.uq_V,        b.ux_V,           b.uy_V,        b.u_demand_V,
                       b.u_limit_V};
  for (std::size_t i = 0; i < sizeof fa_ / sizeof fa_[0]; ++i) {
    if (!same_bits(fa_[i], fb_[i])) return ::testing::AssertionFailure() << "telemetry field " << i;
  }
  if (a.voltage_limited != b.voltage_limited || a.duty_clamped != b.duty_clamped || a.slow_tick != b.slow_tick)
    return ::testing::AssertionFailure() << "telemetry flags";
  return ::testing::AssertionSuccess();
}

::testing::AssertionResult same(const fc::PasmcTelemetry<float>& a, const fc::PasmcTelemetry<float>& b) {
  const float fa_[] = {a.ym_id_A, a.ym_omega_rad_s, a.ym_accel_rad_s2, a.v1,   a.v2,  a.s1,
                       a.s2,      a.eps1,           a.eps2,            a.gam1, a.gam2};
  const float fb_[] = {b.ym_id_A, b.ym_omega_rad_s, b.ym_accel_rad_s2, b.v1,   b.v2,  b.s1,
                       b.s2,      b.eps1,           b.eps2,            b.gam1, b.gam2};
  for (std::size_t i = 0; i < sizeof fa_ / sizeof fa_[0]; ++i) {
    if (!same_bits(fa_[i], fb_[i])) return ::testing::AssertionFailure() << "pasmc telemetry field " << i;
  }
  return ::testing::AssertionSuccess();
}

void run(fc::ControllerKind kind) {
  fc::DriveConfig<float> cfg{};
  cfg.controller = kind;
  cfg.preview = fc::generated::kPreviewGainsDefault;
  fa::ArithDrive app;
  fx::FixedDriveFloat ref;
  app.configure(cfg, fa::Arith::kFixed);
  ref.configure(cfg);
  ASSERT_EQ(app.arith(), fa::Arith::kFixed);

  std::mt19937 rng(7U + static_cast<unsigned>(kind));
  std::normal_distribution<float> noise(0.0F, 0.3F);
  std::uniform_int_distribution<int> odd(0, 499);
  const float specials[] = {std::nanf(""), INFINITY, -INFINITY, 1e9F, -1e9F, 200.0F, 5e-3F};
  const double omega_m = 600.0, period = 50e-6;
  fc::SensorInputs<float> s{};
  const float start_flow = 0.9e-3F;  // 54 L/min
  auto sample = [&](int n) {
    const double th = std::fmod(omega_m * period * n, 2.0 * 3.14159265358979323846);
    for (int k = 0; k < fc::kPhases; ++k) {
      const double ph = 4.0 * th - 2.0943951023931953 * (k % 3) - (k >= 3 ? 0.5235987755982988 : 0.0);
      s.i_phase_A[k] = static_cast<float>(20.0 * std::cos(ph)) + noise(rng);
    }
    s.theta_m_rad = static_cast<float>(th);
    s.vdc_V = 270.0F + noise(rng);
    s.flowmeter_m3_s = start_flow + 1e-6F * noise(rng);
    if (odd(rng) == 0) {  // now and then a value the boundary must count
      const float v = specials[static_cast<std::size_t>(odd(rng)) % (sizeof specials / sizeof specials[0])];
      switch (odd(rng) % 4) {
        case 0: s.i_phase_A[odd(rng) % fc::kPhases] = v; break;
        case 1: s.theta_m_rad = v; break;
        case 2: s.vdc_V = v; break;
        default: s.flowmeter_m3_s = v; break;
      }
    }
  };
  sample(0);
  app.reset_steady(start_flow, s);
  ref.reset_steady(start_flow, s);
  ASSERT_TRUE(same(app.telemetry(), ref.telemetry()));
  for (int n = 1; n <= 40000; ++n) {
    sample(n);
    const float demand = n < 20000 ? start_flow : (odd(rng) == 1 ? std::nanf("") : 0.6e-3F);
    const fc::DriveCommand<float> cmd{demand, n % 9000 != 0};
    fc::DriveOutput<float> oa{}, ob{};
    app.step(s, cmd, oa);
    ref.step(s, cmd, ob);
    for (int k = 0; k < fc::kPhases; ++k) ASSERT_TRUE(same_bits(oa.duty[k], ob.duty[k])) << "step " << n;
    ASSERT_EQ(oa.enable, ob.enable) << "step " << n;
    ASSERT_TRUE(same_bits(app.omega_rad_s(), ref.telemetry().omega_rad_s)) << "step " << n;
    ASSERT_TRUE(same_bits(app.omega_ref_rad_s(), ref.telemetry().omega_ref_rad_s)) << "step " << n;
    ASSERT_TRUE(same_bits(app.u_demand_V(), ref.telemetry().u_demand_V)) << "step " << n;
    ASSERT_TRUE(same_bits(app.u_limit_V(), ref.telemetry().u_limit_V)) << "step " << n;
    ASSERT_EQ(app.voltage_limited(), ref.telemetry().voltage_limited) << "step " << n;
    if (n % 7 == 0 || n > 39900) {  // telemetry read now and then (converted when read), and at the end
      ASSERT_TRUE(same(app.telemetry(), ref.telemetry())) << "step " << n;
      ASSERT_TRUE(same(app.pasmc_telemetry(), ref.pasmc_telemetry())) << "step " << n;
    }
  }
  EXPECT_TRUE(same(app.fixed_drive().fixed().counters(), ref.fixed().counters()));
  EXPECT_TRUE(same(app.fixed_drive().boundary_counter(), ref.boundary_counter()));
  // the specials were counted (the comparison above is not of two clean runs only)
  EXPECT_GT(app.fixed_drive().boundary_counter().nan_input, 0U);
  EXPECT_GT(app.fixed_drive().boundary_counter().saturated, 0U);
}

}  // namespace

TEST(ArithDriveFixed, PiEqualsFixedDriveFloat) { run(fc::ControllerKind::kPi); }
TEST(ArithDriveFixed, SmcEqualsFixedDriveFloat) { run(fc::ControllerKind::kSmc); }
TEST(ArithDriveFixed, PasmcEqualsFixedDriveFloat) { run(fc::ControllerKind::kPasmc); }
