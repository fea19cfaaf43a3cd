// The fixed-point five-phase stage (fixed_five_phase.hpp) against the float law
// of five_phase.hpp instantiated in double, on the same inputs, for each open
// phase; and the hooks of FixedDrive (set_open_phase, the d-q current limit).
//
// Bound: 1e-4 V on u_x, u_y and the budget. From the formats: each stage rounds
// once to Q20 (0.5 LSB = 4.8e-7 V) or Q24/Q30; the constants' quantisation (R Q26,
// p psi Q30, Lz/L Q30, kp Q24) gives below 1e-6 V at 60 A and 1000 rad/s. The
// rest is the free-direction integrator: it rounds to Q20 each step (at most
// 0.5 LSB), errors that add up as a random walk, about 0.5 LSB sqrt(20000) =
// 7e-5 V over the 20000 steps run here (the worst case, all roundings of one sign,
// would be 0.5 LSB per step in line: the bound holds for this seeded, repeatable
// input sequence, not for any sequence). The test prints the largest difference.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "fixed_test_values.hpp"
#include "fuelpump/core/drive.hpp"
#include "fuelpump/core/five_phase.hpp"
#include "fuelpump/core/fixed_drive.hpp"
#include "fuelpump/core/fixed_five_phase.hpp"

namespace fc = fuelpump::core;
namespace fx = fuelpump::core::fixed;

namespace {

using fuelpump::core::fixed::test::d;
using fuelpump::core::fixed::test::q;
double radians(fx::Angle a) { return static_cast<double>(a.turns_u32) * (2.0 * 3.14159265358979323846 / 4294967296.0); }

fc::MotorModel<double> motor_d() {
  const fc::MotorModel<float> f;
  return {f.R_ohm, f.L_H, f.Lz_H, f.psi_Wb, f.J_kgm2, f.B_Nms, f.pole_pairs};
}

constexpr double kBoundV = 1e-4;

}  // namespace

TEST(FixedFivePhase, MatchesTheDoubleLawOnTheSameInputsForEveryOpenPhase) {
  const fc::DriveConfig<float> cfg;
  const fc::MotorModel<double> m = motor_d();
  const double tf = cfg.pwm_period_s;
  const double kp = cfg.xy.kp_V_A, ki = cfg.xy.ki_V_As, vmax = cfg.limits.xy_voltage_max_V;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> cur(-40.0, 40.0), volt(-150.0, 150.0), speed(-900.0, 900.0),
      ang(0.0, 6.283185307179586), noise(-0.5, 0.5);
  double worst = 0.0, worst_budget = 0.0;
  for (int k = 0; k < fc::kPhases; ++k) {
    SCOPED_TRACE(k);
    fx::SatCounter cfg_count;
    fx::FixedFivePhaseXy fixed;
    fixed.configure(cfg, cfg_count);
    fixed.set_open_phase(k);
    EXPECT_TRUE(cfg_count.clean());
    fc::FivePhaseXy<double> twin;
    twin.configure(k);
    using A = fc::PhaseAngles<double>;
    const double c5 = A::cos5[k], s5 = A::sin5[k];
    double i_free = 0.0;  // the free x-y direction: a small R-Lz plant closed by the twin's voltage
    fx::SatCounter c;
    for (int n = 0; n < 20000; ++n) {
      // the same quantised inputs for both
      const fx::Amp ia = q<24>(cur(rng)), ib = q<24>(cur(rng));
      const double i_a = A::cos1[k] * d(ia) + A::sin1[k] * d(ib);
      const double ix_c = -i_a;  // the machine fixes the constrained x-y current
      const fx::Amp ix = q<24>(c5 * ix_c - s5 * i_free), iy = q<24>(s5 * ix_c + c5 * i_free);
      const fx::Volt ua = q<20>(volt(rng)), ub = q<20>(volt(rng));
      const fx::Speed w = q<20>(speed(rng));
      const fx::Angle th = fx::angle_from_radians(q<27>(ang(rng)));
      const fx::SinCosQ30 sc = fx::sin_cos(th);
      const fc::SinCos<double> scd{std::sin(radians(th)), std::cos(radians(th))};
      fx::Volt ux, uy;
      fixed.voltages(ia, ib, ix, iy, ua, ub, w, sc, ux, uy, c);
      const fc::Vsd<double> iv{d(ia), d(ib), d(ix), d(iy)};
      double uxd = 0.0, uyd = 0.0;
      twin.voltages(iv, d(ua), d(ub), m.pole_pairs * d(w), scd, m, kp, ki, vmax, tf, uxd, uyd);
      worst = std::max({worst, std::fabs(d(ux) - uxd), std::fabs(d(uy) - uyd)});
      worst_budget = std::max(worst_budget, std::fabs(d(fixed.budget_V()) - twin.budget_V()));
      const double u_free = -s5 * uxd + c5 * uyd;
      i_free += tf / m.Lz_H * (u_free - m.R_ohm * i_free) + noise(rng);
    }
    EXPECT_TRUE(c.clean()) << "saturated " << c.saturated << " domain " << c.domain;
  }
  std::printf("[ figure ] fixed five-phase x-y stage vs double, 6 x 20000 steps: |du_xy| <= %.3g V, |dbudget| <= %.3g V "
              "(bound %.0e V)\n",
              worst, worst_budget, kBoundV);
  EXPECT_LE(worst, kBoundV);
  EXPECT_LE(worst_budget, kBoundV);
}

// The d-q current limit after the fault: (60 A / sqrt(3.25))^2, the float core's
// share, within one LSB of Q18 of the double value.
TEST(FixedFivePhase, CurrentLimitAfterTheFaultIsTheFloatShare) {
  const fc::DriveConfig<float> cfg;
  fx::SatCounter k;
  fx::FixedFivePhaseXy five;
  five.configure(cfg, k);
  const double imax = static_cast<double>(cfg.limits.current_max_A) * static_cast<double>(fc::kFivePhaseCurrentShare<float>);
  EXPECT_NEAR(d(five.current_max2()), imax * imax, std::ldexp(1.0, -18));
  EXPECT_NEAR(std::sqrt(d(five.current_max2())), 60.0 / std::sqrt(3.25), 1e-5);
}

// Out-of-range inputs: every result held at its format's limit and counted in the
// stage counter, never wrapped (run under UBSan in the sanitizer presets).
TEST(FixedFivePhase, ExtremeInputsSaturateAndAreCounted) {
  const fc::DriveConfig<float> cfg;
  fx::SatCounter k;
  fx::FixedFivePhaseXy five;
  five.configure(cfg, k);
  five.set_open_phase(4);
  fx::SatCounter c;
  fx::Volt ux, uy;
  const fx::SinCosQ30 sc = fx::sin_cos(fx::Angle{0x2000'0000U});
  five.voltages(fx::Amp::max(), fx::Amp::min(), fx::Amp::max(), fx::Amp::min(), fx::Volt::max(), fx::Volt::min(),
                fx::Speed::max(), sc, ux, uy, c);
  EXPECT_GT(c.total(), 0U);
  EXPECT_GE(d(five.budget_V()), 0.0);
  // the free-direction voltage stays within its budget however large the inputs
  const double s5 = fc::PhaseAngles<double>::sin5[4], c5 = fc::PhaseAngles<double>::cos5[4];
  EXPECT_LE(std::fabs(-s5 * d(ux) + c5 * d(uy)), static_cast<double>(cfg.limits.xy_voltage_max_V) + 1e-5);
}

// FixedDrive's hooks: set_open_phase selects the mode (-1 and anything outside 0..5:
// six phases), configure() returns to six phases.
TEST(FixedFivePhase, DriveSelectsTheModeAndConfigureClearsIt) {
  fx::FixedDrive drive;
  drive.configure(fc::DriveConfig<float>{});
  EXPECT_EQ(drive.open_phase(), -1);
  drive.set_open_phase(5);
  EXPECT_EQ(drive.open_phase(), 5);
  drive.set_open_phase(6);
  EXPECT_EQ(drive.open_phase(), -1);
  drive.set_open_phase(2);
  drive.configure(fc::DriveConfig<float>{});
  EXPECT_EQ(drive.open_phase(), -1);
  EXPECT_TRUE(drive.counters().config.clean());
}
