// The 60 A current limit (DriveLimits::current_max_A) on every paper case, every
// controller, both arithmetics, closed loop (issues 10/11: "270 V and 60 A limits
// active"). Before the measured model error (controller_io.hpp UqModelError,
// fixed_drive.hpp FixedUqModelError) the nominal model's bound let Case 2.2's
// PASMC reach 63.6 A and SMC 62.4 A.
//
// What is bounded, at the sampling instants (one row per PWM period, the plant's
// true currents, no sensor noise):
// - |iq| <= 60 A + kIqMarginA: the quantity the uq window bounds;
// - |i_dq| and every |phase current| <= 60 A + kDqMarginA.
// The tolerances, and why:
// - kIqMarginA: the window bounds iq two periods on from a residual low-passed
//   over about 16 periods; Case 2.2's inductance 10 % below the model's moves iq
//   11 % further than predicted on each step, an error proportional to the step
//   (up to 2.5 A per period on the PASMC's fastest swing) that the low-pass
//   follows only in part;
// - kDqMarginA: the window bounds iq against sqrt(Imax^2 - id^2) with id at the
//   start of the period the command acts in; the d command's own motion over that
//   period (SMC's printed sgn law bangs ud to the voltage limit: 6 A per period)
//   is the d controller's, not the bound's.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <tuple>

#include "closed_loop.hpp"
#include "fuelpump/core/controller_io.hpp"
#include "fuelpump/core/fixed/fixed_float.hpp"
#include "fuelpump/core/fixed_drive.hpp"

namespace fs = fuelpump::sim;
namespace fc = fuelpump::core;
namespace fx = fuelpump::core::fixed;
using fuelpump::app::Arith;

namespace {

constexpr double kLimitA = 60.0;    // DriveLimits<float>{}.current_max_A, checked below
constexpr double kIqMarginA = 0.5;
constexpr double kDqMarginA = 1.0;

class CurrentLimit : public ::testing::TestWithParam<std::tuple<const char*, fc::ControllerKind, Arith>> {};

TEST_P(CurrentLimit, PeakCurrentWithinTheLimit) {
  ASSERT_DOUBLE_EQ(static_cast<double>(fc::DriveLimits<float>{}.current_max_A), kLimitA);
  const auto [case_id, controller, arith] = GetParam();
  fs::RunOptions o;
  o.controller = controller;
  o.arith = arith;
  double peak_phase = 0.0;
  o.on_period = [&peak_phase](const fuelpump::app::FirmwareApp&, const fuelpump::plant::Plant& pl) {
    for (const double i : pl.outputs().i_phase_A) peak_phase = std::max(peak_phase, std::fabs(i));
  };
  const fs::RunResult r = fs::run_closed_loop(fs::load_scenario(fs::scenario_path_for_case(case_id)), o);
  ASSERT_FALSE(r.rows.empty());
  EXPECT_EQ(r.safe_stops, 0U);
  double peak_iq = 0.0;
  for (const fs::TraceRow& w : r.rows) peak_iq = std::max(peak_iq, std::fabs(w.iq_A));
  std::printf("[ figure ] case %s %s %s: peak |iq| %.3f A, |i_dq| %.3f A, phase %.3f A\n", case_id,
              fs::controller_name(controller), fuelpump::app::arith_name(arith), peak_iq, r.max_abs_current_A,
              peak_phase);
  EXPECT_LE(peak_iq, kLimitA + kIqMarginA) << "case " << case_id << ": |iq| peak";
  EXPECT_LE(r.max_abs_current_A, kLimitA + kDqMarginA) << "case " << case_id << ": |i_dq| peak";
  EXPECT_LE(peak_phase, kLimitA + kDqMarginA) << "case " << case_id << ": phase current peak";
  EXPECT_GT(peak_iq, 0.0);
}

INSTANTIATE_TEST_SUITE_P(
    AllCases, CurrentLimit,
    ::testing::Combine(::testing::Values("1", "2.1", "2.2", "3"),
                       ::testing::Values(fc::ControllerKind::kPi, fc::ControllerKind::kSmc, fc::ControllerKind::kPasmc),
                       ::testing::Values(Arith::kFloat, Arith::kFixed)),
    [](const ::testing::TestParamInfo<CurrentLimit::ParamType>& i) {
      std::string c = std::get<0>(i.param);
      for (char& ch : c)
        if (ch == '.') ch = '_';
      const fc::ControllerKind k = std::get<1>(i.param);
      const char* ctrl = k == fc::ControllerKind::kPi ? "pi" : k == fc::ControllerKind::kSmc ? "smc" : "pasmc";
      return "case" + c + "_" + ctrl + (std::get<2>(i.param) == Arith::kFixed ? "_fixed" : "_float");
    });

// The fixed window (FixedUqModelError, bound_uq_fixed) against the float one
// (UqModelError<float>, bound_uq_for_current), two steps each from the same state:
// step A sets the prediction from an applied uq, step B (iq moved by a grid step)
// takes its residual. The grid covers both signs of speed and current, residuals of
// both signs within and beyond kErrorMax_V, iq beyond the limit and the window that
// N and S do not share (iq_limit near 0): the same estimate, window and bounded uq
// within kWindowTolV (float32 rounding of sums near 3000 V: 2.4e-4 V per ulp).
TEST(CurrentBoundWindow, FixedMatchesFloatOnAGrid) {
  constexpr double kWindowTolV = 2e-3;
  const fc::MotorModel<float> mf{};
  constexpr float kTf = 50e-6F;
  fx::SatCounter k{};
  const fx::FixedMotor m = fx::make_fixed_motor(mf, static_cast<double>(kTf), k);
  ASSERT_EQ(k.saturated, 0U);
  const auto fixed_in = [](float id, float iq, float omega, float ilim, fx::SatCounter& c) {
    fx::FixedFastInputs fin{};
    fin.id_A = fx::from_double<24>(static_cast<double>(id), c);
    fin.iq_A = fx::from_double<24>(static_cast<double>(iq), c);
    fin.mech.omega_rad_s = fx::from_double<20>(static_cast<double>(omega), c);
    fin.iq_limit_A = fx::from_double<24>(static_cast<double>(ilim), c);
    fin.u_limit_V = fx::from_double<20>(150.0, c);
    return fin;
  };
  const auto float_in = [](float id, float iq, float omega, float ilim) {
    fc::FastInputs<float> in{};
    in.id_A = id;
    in.iq_A = iq;
    in.mech.omega_rad_s = omega;
    in.iq_limit_A = ilim;
    in.u_limit_V = 150.0F;
    return in;
  };
  constexpr double kQ50 = 1125899906842624.0;  // 2^50
  int acted = 0, narrowed_hi = 0, narrowed_lo = 0, s_whole = 0, capped = 0, n = 0;
  double worst = 0.0;
  for (float omega : {-700.0F, -300.0F, 0.0F, 150.0F, 640.0F})
    for (float id : {-30.0F, 0.0F, 12.0F})
      for (float iq : {-65.0F, 0.0F, 35.0F, 59.5F})
        for (float ilim : {0.0F, 1.0F, 40.0F, 60.0F})
          for (float uq_a : {-250.0F, -40.0F, 0.0F, 120.0F, 250.0F})
            for (float diq : {-12.0F, -1.5F, 0.0F, 2.0F, 9.0F})
              for (float uq : {-250.0F, 0.0F, 30.0F, 250.0F}) {
                fc::UqModelError<float> ef;
                ef.reset();
                (void)ef.window(mf, float_in(id, iq, omega, ilim), kTf);
                ef.applied(uq_a);
                // step B at iq + diq (a multiple of 0.5 A: exact in both); the residual is
                // L/Tf diq against the step the applied uq_a gives on the model
                const float iq_b = iq + diq;
                const fc::UqWindow<float> wf = ef.window(mf, float_in(id, iq_b, omega, ilim), kTf);
                float uq_f = uq;
                const bool acted_f = fc::bound_uq_for_current(wf, uq_f);

                fx::SatCounter c{};
                fx::FixedUqModelError ex;
                ex.reset();
                const fx::FixedFastInputs fa = fixed_in(id, iq, omega, ilim, c);
                (void)ex.window(m, fa, fx::mul<26>(m.pL, fa.mech.omega_rad_s, c), c);
                ex.applied(fx::from_double<20>(static_cast<double>(uq_a), c));
                const fx::FixedFastInputs fb = fixed_in(id, iq_b, omega, ilim, c);
                const fx::FixedUqWindow wx = ex.window(m, fb, fx::mul<26>(m.pL, fb.mech.omega_rad_s, c), c);
                fx::Volt uq_x = fx::from_double<20>(static_cast<double>(uq), c);
                const bool acted_x = fx::bound_uq_fixed(wx, uq_x, c);
                ASSERT_EQ(c.saturated, 0U);
                const std::string at = "omega " + std::to_string(omega) + " id " + std::to_string(id) + " iq " +
                                       std::to_string(iq) + " ilim " + std::to_string(ilim) + " uq_a " +
                                       std::to_string(uq_a) + " diq " + std::to_string(diq) + " uq " +
                                       std::to_string(uq);
                const double d_lo = std::fabs(static_cast<double>(wx.lo_q50) / kQ50 - static_cast<double>(wf.lo_V));
                const double d_hi = std::fabs(static_cast<double>(wx.hi_q50) / kQ50 - static_cast<double>(wf.hi_V));
                const double d_e = std::fabs(fx::to_double(ex.error_V()) - static_cast<double>(ef.error_V()));
                const double d_u = std::fabs(fx::to_double(uq_x) - static_cast<double>(uq_f));
                worst = std::max({worst, d_lo, d_hi, d_e, d_u});
                EXPECT_LE(d_lo, kWindowTolV) << at;
                EXPECT_LE(d_hi, kWindowTolV) << at;
                EXPECT_LE(d_e, kWindowTolV) << at;
                EXPECT_LE(d_u, kWindowTolV) << at;
                const double edge = std::min(std::fabs(static_cast<double>(uq - wf.lo_V)),
                                             std::fabs(static_cast<double>(uq - wf.hi_V)));
                if (edge > kWindowTolV) {  // on an edge either answer gives the same uq
                  EXPECT_EQ(acted_x, acted_f) << at;
                }
                EXPECT_LE(wf.lo_V, wf.hi_V) << at;
                // the nominal window of step B, to see which branch the grid reached
                const fc::UqWindow<float> nom = fc::uq_window_for_current(mf, float_in(id, iq_b, omega, ilim), kTf);
                const float e = ef.error_V();
                if (e > 0.0F && wf.lo_V == nom.lo_V) ++narrowed_hi;
                if (e < 0.0F && wf.hi_V == nom.hi_V) ++narrowed_lo;
                if (wf.lo_V != nom.lo_V && wf.hi_V != nom.hi_V) ++s_whole;
                if (std::fabs(static_cast<double>(e)) >= 0.99 * static_cast<double>(fc::UqModelError<float>::kGain * fc::UqModelError<float>::kErrorMax_V)) ++capped;
                acted += acted_f ? 1 : 0;
                ++n;
              }
  std::printf("[ figure ] fixed vs float window, %d points: largest difference %.3g V (bound %.3g V)\n", n, worst,
              kWindowTolV);
  EXPECT_GT(acted, n / 4);     // the grid reaches the bound
  EXPECT_GT(narrowed_hi, 0);   // a positive error narrows the upper side only
  EXPECT_GT(narrowed_lo, 0);   // a negative one the lower side only
  EXPECT_GT(s_whole, 0);       // and the window N and S do not share
  EXPECT_GT(capped, 0);        // residuals beyond kErrorMax_V
}

// The window itself, on the float model: where the model is right the measured
// error is zero and the window is the nominal one; a plant whose iq runs ahead of
// the prediction by d amps a period moves the upper edge down by kHorizon d L/Tf
// and leaves the lower edge; the estimate never passes kErrorMax_V.
TEST(CurrentBoundWindow, MeasuredErrorNarrowsOnlyTheShortSide) {
  const fc::MotorModel<float> mf{};
  constexpr float kTf = 50e-6F;
  const float k = mf.L_H / kTf;
  fc::FastInputs<float> in{};
  in.id_A = -5.0F;
  in.iq_A = 40.0F;
  in.mech.omega_rad_s = 600.0F;
  in.iq_limit_A = 59.0F;
  // a model plant: Eq.(1) with the model's parameters, plus d amps per period
  const auto run = [&](float d_A, int steps) {
    fc::UqModelError<float> e;
    e.reset();
    fc::FastInputs<float> x = in;
    fc::UqWindow<float> w{};
    for (int i = 0; i < steps; ++i) {
      w = e.window(mf, x, kTf);
      const float uq = 0.5F * (w.lo_V + w.hi_V);  // a command inside the window
      e.applied(uq);
      const float we = mf.pole_pairs * x.mech.omega_rad_s;
      const float next =
          x.iq_A + (uq - mf.R_ohm * x.iq_A - we * (mf.L_H * x.id_A + mf.psi_Wb)) / k + d_A;
      x = in;
      x.iq_A = next;
    }
    return std::tuple<fc::UqWindow<float>, float, fc::FastInputs<float>>{w, e.error_V(), x};
  };
  {
    const auto [w, err, x] = run(0.0F, 200);
    const fc::UqWindow<float> nom = fc::uq_window_for_current(mf, x, kTf);
    EXPECT_NEAR(err, 0.0F, 1e-3F);
    EXPECT_NEAR(w.lo_V, nom.lo_V, 2e-3F);
    EXPECT_NEAR(w.hi_V, nom.hi_V, 2e-3F);
  }
  {
    const float d = 1.6F;  // Case 2.2 at top speed: 38 V / 24 Ohm
    const auto [w, err, x] = run(d, 200);
    const fc::UqWindow<float> nom = fc::uq_window_for_current(mf, x, kTf);
    EXPECT_NEAR(err, d * k, 0.05F);
    EXPECT_NEAR(w.hi_V, nom.hi_V - 2.0F * d * k, 0.1F);
    EXPECT_NEAR(w.lo_V, nom.lo_V, 2e-3F);
  }
  {
    const auto [w, err, x] = run(-1.6F, 200);
    const fc::UqWindow<float> nom = fc::uq_window_for_current(mf, x, kTf);
    EXPECT_NEAR(w.lo_V, nom.lo_V + 2.0F * 1.6F * k, 0.1F);
    EXPECT_NEAR(w.hi_V, nom.hi_V, 2e-3F);
    EXPECT_LT(err, 0.0F);
  }
  {
    const auto [w, err, x] = run(20.0F, 200);  // 480 V a period: beyond kErrorMax_V
    EXPECT_NEAR(err, fc::UqModelError<float>::kErrorMax_V, 1e-3F);
    (void)w;
    (void)x;
  }
}

}  // namespace
