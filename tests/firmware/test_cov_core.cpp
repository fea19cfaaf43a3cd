// The control core's edge paths that the closed-loop tests never take
// (test_cov_*: each branch with the behaviour it pins):
//   - round_to_int saturates at the int32 range and gives 0 for NaN;
//   - the reference's preview, horizon and lead are cut to their buffers, in
//     float and in fixed point alike, and a zero filter pole passes the demand
//     straight through (fixed: 1 - a exactly 1);
//   - an open phase outside 0..5 is the healthy six-phase drive, in both cores;
//   - the fixed SMC's boundary layers (sat(s / layer)) against the double law;
//   - the cascaded PI holds both current integrators while the voltage is
//     limited, in float and in fixed point;
//   - a SatCounter's total saturates instead of wrapping to "clean".
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>

#include "fixed_test_values.hpp"
#include "fuelpump/core/drive.hpp"
#include "fuelpump/core/fixed_drive.hpp"
#include "fuelpump_preview_gains_default.hpp"

namespace fc = fuelpump::core;
namespace fx = fuelpump::core::fixed;

namespace {
constexpr double kTf = 50e-6;
constexpr float kLpm = 1e-3F / 60.0F;

using fuelpump::core::fixed::test::d;
using fuelpump::core::fixed::test::q;
fc::MotorModel<double> motor_d() {
  const fc::MotorModel<float> f;
  return {f.R_ohm, f.L_H, f.Lz_H, f.psi_Wb, f.J_kgm2, f.B_Nms, f.pole_pairs};
}
fc::SensorInputs<float> sample() {
  fc::SensorInputs<float> s{};
  s.i_phase_A[0] = 3.0F;
  s.i_phase_A[1] = -1.0F;
  s.i_phase_A[2] = -2.0F;
  s.i_phase_A[3] = 2.5F;
  s.i_phase_A[4] = -0.5F;
  s.i_phase_A[5] = -2.0F;
  s.theta_m_rad = 1.2F;
  s.vdc_V = 270.0F;
  s.flowmeter_m3_s = 35.0F * kLpm;
  return s;
}
}  // namespace

TEST(CovScalarMath, RoundToIntSaturatesAndGivesZeroForNaN) {
  volatile float huge = 3.0e9F;  // volatile: judged at run time, as the firmware's inputs are
  EXPECT_EQ(fc::round_to_int(static_cast<float>(huge)), INT32_MAX);
  EXPECT_EQ(fc::round_to_int(-static_cast<float>(huge)), INT32_MIN);
  EXPECT_EQ(fc::round_to_int(2147483647.0), INT32_MAX);
  EXPECT_EQ(fc::round_to_int(-2147483648.0), INT32_MIN);
  EXPECT_EQ(fc::round_to_int(std::numeric_limits<float>::infinity()), INT32_MAX);
  EXPECT_EQ(fc::round_to_int(std::numeric_limits<double>::quiet_NaN()), 0);
  EXPECT_EQ(fc::round_to_int(2.5F), 3);   // half away from zero
  EXPECT_EQ(fc::round_to_int(-2.5F), -3);
  EXPECT_EQ(fc::round_to_int(2147483000.0), 2147483000);  // inside the range: exact
}

// Preview, horizon and lead beyond the buffers are the buffers' sizes (32, 32,
// 16 steps), in float and in fixed point. Against a reference with lead 15 and
// horizon 31 (inside the buffers): a lead of 16 is the same window one sample
// further on, and a horizon of 32 the same shaped demand one push later.
TEST(CovReference, PreviewHorizonAndLeadAreCutToTheirBuffers) {
  const fc::FlowToSpeed<float> map{fc::PumpModel<float>{}};
  const float ts = 5e-4F;
  const float pole = fc::exp_of(-ts / 0.01F);  // the drive's shaping filter (10 ms)
  constexpr std::size_t kM = fc::kMaxPreviewSteps;
  fc::FlowReference<float> big, ref;
  big.configure(1000, 1000, pole, ts, map, 1000);
  ref.configure(kM, fc::kMaxLeadSteps - 1, pole, ts, map, kM - 1);
  EXPECT_EQ(big.preview_steps(), kM);
  fx::SatCounter cfg;
  fx::FixedFlowToSpeed fmap;
  fmap.configure(fc::PumpModel<float>{}, cfg);
  fx::FixedFlowReference fbig, fref;
  fbig.configure(1000, 1000, pole, ts, fmap, 1000, cfg);
  fref.configure(kM, fc::kMaxLeadSteps - 1, pole, ts, fmap, kM - 1, cfg);
  ASSERT_TRUE(cfg.clean());
  EXPECT_EQ(fbig.preview_steps(), kM);
  big.reset(20.0F * kLpm);
  ref.reset(20.0F * kLpm);
  fbig.reset(q<40>(20.0 / 60000.0));
  fref.reset(q<40>(20.0 / 60000.0));
  fc::ReferenceWindow<float> wb, wr;
  fx::FixedReferenceWindow fwb, fwr;
  fx::SatCounter c;
  float ref_shaped_before = ref.shaped_now_m3_s();
  fx::Flow fref_shaped_before = fwr.shaped_now_m3_s;
  fref.window(fwr, c);
  fref_shaped_before = fwr.shaped_now_m3_s;
  for (int k = 0; k < 200; ++k) {
    const float demand = (k < 10 ? 20.0F : (k < 60 ? 56.0F : 30.0F)) * kLpm;
    big.push(demand);
    ref.push(demand);
    fbig.push(q<40>(static_cast<double>(demand)), c);
    fref.push(q<40>(static_cast<double>(demand)), c);
    big.window(wb);
    ref.window(wr);
    fbig.window(fwb, c);
    fref.window(fwr, c);
    ASSERT_EQ(wb.steps, kM);
    ASSERT_EQ(fwb.steps, kM);
    // horizon 32: the shaped demand of the horizon-31 reference one push earlier
    ASSERT_EQ(wb.shaped_now_m3_s, ref_shaped_before) << k;
    ASSERT_EQ(fwb.shaped_now_m3_s.raw(), fref_shaped_before.raw()) << k;
    ref_shaped_before = wr.shaped_now_m3_s;
    fref_shaped_before = fwr.shaped_now_m3_s;
    // lead 16: the lead-15 window one sample on
    for (std::size_t j = 0; j < kM; ++j) {
      ASSERT_EQ(wb.flow_m3_s[j], wr.flow_m3_s[j + 1]) << k << " " << j;
      ASSERT_EQ(fwb.flow_m3_s[j].raw(), fwr.flow_m3_s[j + 1].raw()) << k << " " << j;
    }
  }
  EXPECT_TRUE(c.clean());
  EXPECT_NEAR(wb.omega_rad_s[kM], map.speed_rad_s(30.0F * kLpm), 0.5F);
}

// A zero filter pole (no shaping): the shaped demand is the raw demand of the
// period before, in float and in fixed point (1 - a = 1 exactly: INT32_MAX in Q31).
TEST(CovReference, AZeroPolePassesTheDemandStraightThrough) {
  const fc::FlowToSpeed<float> map{fc::PumpModel<float>{}};
  fc::FlowReference<float> r;
  r.configure(0, 0, 0.0F, 5e-4F, map, 0);
  fx::SatCounter cfg;
  fx::FixedFlowToSpeed fmap;
  fmap.configure(fc::PumpModel<float>{}, cfg);
  fx::FixedFlowReference fr;
  fr.configure(0, 0, 0.0, 5e-4, fmap, 0, cfg);
  ASSERT_TRUE(cfg.clean());
  r.reset(20.0F * kLpm);
  fr.reset(q<40>(20.0 / 60000.0));
  fx::SatCounter c;
  const float demands[] = {30.0F, 45.0F, 10.0F};
  for (float lpm : demands) {
    r.push(lpm * kLpm);
    fr.push(q<40>(static_cast<double>(lpm * kLpm)), c);
  }
  // horizon 0: the demand for now is the last one pushed, filtered through a = 0
  fc::ReferenceWindow<float> w;
  r.window(w);
  fx::FixedReferenceWindow fw;
  fr.window(fw, c);
  EXPECT_EQ(r.shaped_now_m3_s(), 45.0F * kLpm);
  EXPECT_NEAR(d(fw.shaped_now_m3_s), static_cast<double>(45.0F * kLpm), 2e-12);
  EXPECT_EQ(w.flow_m3_s[0], 45.0F * kLpm);  // no lead: the window starts at the shaped demand
  EXPECT_NEAR(d(fw.flow_m3_s[0]), static_cast<double>(45.0F * kLpm), 2e-12);
  // and its slope is toward the newest raw demand (10 L/min), reached in one period
  const float expected_slope = (map.speed_rad_s(10.0F * kLpm) - map.speed_rad_s(45.0F * kLpm)) / 5e-4F;
  EXPECT_NEAR(w.omega_dot_rad_s2, expected_slope, 1e-3F * std::fabs(expected_slope));
  // an unshaped step's slope (-8e5 rad/s^2) is beyond Accel's Q15 range: held at its
  // minimum and counted, never wrapped
  EXPECT_LT(expected_slope, -65536.0F);
  EXPECT_EQ(fw.omega_dot_rad_s2.raw(), INT32_MIN);
  EXPECT_GT(c.saturated, 0U);
}

// set_open_phase outside 0..5: six phases, and the step is the healthy drive's, bit for bit.
TEST(CovDrive, AnOpenPhaseOutsideZeroToFiveIsTheSixPhaseDrive) {
  fc::DriveConfig<float> cfg;
  cfg.preview = fc::generated::kPreviewGainsDefault;
  fc::Drive<float> healthy, odd;
  fx::FixedDrive fhealthy, fodd;
  healthy.configure(cfg);
  odd.configure(cfg);
  fhealthy.configure(cfg);
  fodd.configure(cfg);
  const fc::SensorInputs<float> s = sample();
  healthy.reset_steady(35.0F * kLpm, s);
  odd.reset_steady(35.0F * kLpm, s);
  odd.set_open_phase(2);
  EXPECT_EQ(odd.open_phase(), 2);
  for (int bad : {6, -2, 100}) {
    odd.set_open_phase(bad);
    EXPECT_EQ(odd.open_phase(), -1) << bad;
    fodd.set_open_phase(3);
    EXPECT_EQ(fodd.open_phase(), 3);
    fodd.set_open_phase(bad);
    EXPECT_EQ(fodd.open_phase(), -1) << bad;
  }
  fc::DriveOutput<float> a{}, b{};
  const fc::DriveCommand<float> cmd{35.0F * kLpm, true};
  for (int k = 0; k < 30; ++k) {
    healthy.step(s, cmd, a);
    odd.step(s, cmd, b);
    for (int p = 0; p < fc::kPhases; ++p) ASSERT_EQ(a.duty[p], b.duty[p]) << k << " " << p;
  }
}

// The fixed SMC with boundary layers (sat(s / layer) instead of sgn) against
// the double law: inside and outside the layers.
TEST(CovFixedSmc, BoundaryLayersMatchTheDoubleLaw) {
  const fc::MotorModel<double> m = motor_d();
  fc::DriveConfig<float> cf;
  cf.smc.layer1_A = 0.5F;
  cf.smc.layer2_rad_s2 = 200.0F;
  fx::SatCounter cfg;
  const fx::FixedMotor mq = fx::make_fixed_motor(cf.motor, kTf, cfg);
  fx::FixedSmc sq;
  sq.configure(cf.smc, kTf, cfg);
  ASSERT_TRUE(cfg.clean());
  const fc::SmcGains<double> sg{cf.smc.beta1, cf.smc.beta2, cf.smc.rho1, cf.smc.rho2, cf.smc.eta1, cf.smc.eta2,
                                cf.smc.layer1_A, cf.smc.layer2_rad_s2};
  std::mt19937 rng(7);
  // small errors: s inside the layers about half the time
  std::uniform_real_distribution<double> cur(-40.0, 40.0), spd(100.0, 1000.0), small(-1.0, 1.0);
  double worst = 0.0;
  int inside1 = 0, inside2 = 0;
  for (int n = 0; n < 4000; ++n) {
    fc::Smc<double> sd;
    sd.configure(m, sg, kTf);
    sd.reset();
    sq.reset();
    fx::FixedFastInputs iq{};
    iq.id_A = q<24>(cur(rng) * 0.3);
    iq.iq_A = q<24>(cur(rng));
    iq.mech = {fx::Angle{}, q<20>(spd(rng)), q<15>(100.0 * small(rng)), q<24>(5.0)};
    iq.u_limit_V = q<20>(1500.0);
    iq.iq_limit_A = q<24>(60.0);
    const fc::FastInputs<double> id{d(iq.id_A), d(iq.iq_A),
                                    {0.0, d(iq.mech.omega_rad_s), d(iq.mech.accel_rad_s2), d(iq.mech.load_torque_Nm)},
                                    d(iq.u_limit_V), d(iq.iq_limit_A)};
    const fx::Amp idr = q<24>(d(iq.id_A) + 0.8 * small(rng));
    const fx::Speed wr = q<20>(d(iq.mech.omega_rad_s) + 2.0 * small(rng));
    const fx::Accel ar = q<15>(d(iq.mech.accel_rad_s2) + 100.0 * small(rng));
    const fx::Jerk jr = q<1>(1e4);
    fx::SatCounter c;
    const fx::Ohm weL = fx::mul<26>(mq.pL, iq.mech.omega_rad_s, c);
    const fx::FixedVoltageCommand uq = sq.fast_step(mq, iq, weL, idr, wr, ar, jr, c);
    const fc::VoltageCommand<double> ud = sd.fast_step(id, fc::SmcReference<double>{d(idr), 0.0, d(wr), d(ar), d(jr)});
    ASSERT_TRUE(c.clean());
    inside1 += std::fabs(sd.s1()) < sg.layer1_A;
    inside2 += std::fabs(sd.s2()) < sg.layer2_rad_s2;
    worst = std::max({worst, std::fabs(d(uq.ud_V) - ud.ud_V), std::fabs(d(uq.uq_V) - ud.uq_V)});
  }
  std::printf("SMC with layers: largest |fixed - double| %.3g V; s1 inside %d, s2 inside %d of 4000\n", worst,
              inside1, inside2);
  EXPECT_GT(inside1, 100);  // both sides of each layer were exercised
  EXPECT_GT(inside2, 100);
  EXPECT_LT(inside1, 3900);
  EXPECT_LT(inside2, 3900);
  EXPECT_LT(worst, 1e-3);
}

// The float and fixed cascaded PIs of the default gains, side by side.
class CovPi : public ::testing::Test {
 protected:
  void SetUp() override {
    pf.configure(cf.pi, static_cast<float>(kTf), static_cast<float>(10 * kTf));
    fx::SatCounter cfg;
    pq.configure(cf.pi, kTf, 10 * kTf, cfg);
    ASSERT_TRUE(cfg.clean());
  }
  const fc::DriveConfig<float> cf;
  fc::CascadedPi<float> pf;
  fx::FixedCascadedPi pq;
};

// The current PIs integrate only while the command is inside the voltage circle.
TEST_F(CovPi, CurrentIntegratorsHoldWhileTheVoltageIsLimited) {
  const auto run = [&](float limit_V) {
    pf.reset(10.0F, 5.0F, 100.0F);
    pq.reset(q<24>(10.0), q<20>(5.0), q<20>(100.0));
    fc::FastInputs<float> in{};
    in.id_A = -1.0F;
    in.iq_A = 8.0F;  // below the 10 A reference: the q error integrates when allowed
    in.u_limit_V = limit_V;
    in.iq_limit_A = 60.0F;
    fx::FixedFastInputs fin{};
    fin.id_A = q<24>(-1.0);
    fin.iq_A = q<24>(8.0);
    fin.u_limit_V = q<20>(limit_V);
    fin.iq_limit_A = q<24>(60.0);
    fx::SatCounter c;
    const fc::VoltageCommand<float> a1 = pf.fast_step(in, 0.0F, 270.0F);
    const fc::VoltageCommand<float> a2 = pf.fast_step(in, 0.0F, 270.0F);
    const fx::FixedVoltageCommand b1 = pq.fast_step(fin, fx::Amp::zero(), q<20>(270.0), c);
    const fx::FixedVoltageCommand b2 = pq.fast_step(fin, fx::Amp::zero(), q<20>(270.0), c);
    EXPECT_EQ(a1.limited, b1.limited);
    EXPECT_EQ(a2.limited, b2.limited);
    EXPECT_NEAR(d(b2.uq_V), a2.uq_V, 1e-3);
    return std::make_pair(a2.uq_V - a1.uq_V, d(b2.uq_V) - d(b1.uq_V));
  };
  // unlimited: the second step's q voltage is larger by ki Ts e (216 V/(A s) * 50 us * 2 A)
  const auto free = run(1000.0F);
  EXPECT_NEAR(free.first, 0.8 * 270.0 * kTf * 2.0, 1e-4);
  EXPECT_NEAR(free.second, 0.8 * 270.0 * kTf * 2.0, 1e-4);
  // limited (the 100 V integrator alone is beyond 50 V): the command stays the same
  const auto held = run(50.0F);
  EXPECT_EQ(held.first, 0.0F);
  EXPECT_EQ(held.second, 0.0);
}

// The speed PI's reference is limited at the slow step, and its integrator holds while
// the reference sits at that limit with the error pushing further (float and fixed): after
// 50 slow steps of +500 rad/s error at the 60 A limit, one step of -100 rad/s brings the
// reference straight back to 58 - 1 = 57 A. A wound-up integrator (+62.5 A) would keep it
// at 60 A, and the current loop, fed iq = 57 A, would answer with about 40 V on q.
TEST_F(CovPi, SpeedIntegratorHoldsWhileTheReferenceIsAtItsLimit) {
  pf.reset(58.0F, 0.0F, 0.0F);
  pq.reset(q<24>(58.0), fx::Volt::zero(), fx::Volt::zero());
  fx::SatCounter c;
  for (int k = 0; k < 50; ++k) {
    pf.slow_step(500.0F, 0.0F, 60.0F);
    pq.slow_step(q<20>(500.0), fx::Speed::zero(), q<24>(60.0), c);
    ASSERT_EQ(pf.iq_ref_A(), 60.0F) << k;
  }
  pf.slow_step(0.0F, 100.0F, 60.0F);
  pq.slow_step(fx::Speed::zero(), q<20>(100.0), q<24>(60.0), c);
  EXPECT_NEAR(pf.iq_ref_A(), 57.0F, 1e-4);
  fc::FastInputs<float> in{};
  in.iq_A = 57.0F;
  in.u_limit_V = 1000.0F;
  in.iq_limit_A = 60.0F;
  fx::FixedFastInputs fin{};
  fin.iq_A = q<24>(57.0);
  fin.u_limit_V = q<20>(1000.0);
  fin.iq_limit_A = q<24>(60.0);
  const fc::VoltageCommand<float> a = pf.fast_step(in, 0.0F, 270.0F);
  const fx::FixedVoltageCommand b = pq.fast_step(fin, fx::Amp::zero(), q<20>(270.0), c);
  EXPECT_NEAR(a.uq_V, 0.0F, 1e-2);
  EXPECT_NEAR(d(b.uq_V), 0.0, 1e-2);
  EXPECT_TRUE(c.clean());
}

TEST(CovSatCounter, TheTotalSaturatesInsteadOfWrapping) {
  fx::SatCounter c;
  c.saturated = UINT32_MAX;
  c.div_by_zero = 1;
  EXPECT_EQ(c.total(), UINT32_MAX);
  EXPECT_FALSE(c.clean());
  fx::SatCounter e;
  e.nan_input = UINT32_MAX - 1U;
  e.domain = 5;
  EXPECT_EQ(e.total(), UINT32_MAX);
  fx::detail::bump(c.saturated);  // a counter at its maximum stays there
  EXPECT_EQ(c.saturated, UINT32_MAX);
}

// round_to_int's one-compare fast path gives what the three checks in order give,
// for every input: the edges of the int32 range (float and double), NaN, infinities,
// signed zeros, halves, and a stride through every float bit pattern.
namespace {
template <typename T>
std::int32_t round_to_int_checks_in_order(T x) {
  if (!(x == x)) return 0;
  if (x >= T(2147483647.0)) return INT32_MAX;
  if (x <= T(-2147483648.0)) return INT32_MIN;
  return static_cast<std::int32_t>(x >= T(0) ? x + T(0.5) : x - T(0.5));
}
}  // namespace

TEST(CovScalarMath, RoundToIntFastPathEqualsTheChecksInOrder) {
  for (double x : {2147483647.0, 2147483647.4, 2147483647.5, 2147483647.6, 2147483646.5, 2147483648.0,
                   -2147483647.4, -2147483647.5, -2147483647.6, -2147483648.0, -2147483648.4, -2147483649.0, 0.5,
                   -0.5, 1.5, -1.5, 0.0, -0.0, 1e300, -1e300}) {
    EXPECT_EQ(fc::round_to_int(x), round_to_int_checks_in_order(x)) << x;
    const float f = static_cast<float>(x);
    EXPECT_EQ(fc::round_to_int(f), round_to_int_checks_in_order(f)) << f;
  }
  for (double x : {std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                   std::numeric_limits<double>::quiet_NaN()}) {
    EXPECT_EQ(fc::round_to_int(x), round_to_int_checks_in_order(x));
    EXPECT_EQ(fc::round_to_int(static_cast<float>(x)), round_to_int_checks_in_order(static_cast<float>(x)));
  }
  // every 251st float bit pattern (17 million of them), both signs, NaNs included
  std::uint64_t differ = 0;
  for (std::uint64_t b = 0; b <= 0xFFFFFFFFULL; b += 251U) {
    const auto bits = static_cast<std::uint32_t>(b);
    float f;
    std::memcpy(&f, &bits, sizeof f);
    if (fc::round_to_int(f) != round_to_int_checks_in_order(f)) ++differ;
  }
  EXPECT_EQ(differ, 0U);
}
