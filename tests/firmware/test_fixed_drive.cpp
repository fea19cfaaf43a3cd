// Each stage of the fixed-point drive (fixed_drive.hpp) against its float twin
// of the core instantiated in double (the exact law) on the same inputs. The
// bound of each test is stated next to it, from the formats of the stage
// (docs/fixed_point.md, "Formats as built"); each test also prints the
// largest difference it measured.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "fixed_test_values.hpp"
#include "fuelpump/core/drive.hpp"
#include "fuelpump/core/fixed_drive.hpp"
#include "fuelpump/core/fixed_drive_float.hpp"
#include "fuelpump_preview_gains_default.hpp"

namespace fc = fuelpump::core;
namespace fx = fuelpump::core::fixed;

namespace {

using fuelpump::core::fixed::test::d;
using fuelpump::core::fixed::test::q;
fx::Angle angle_of(double rad) {
  fx::SatCounter c;
  return fx::angle_from_radians(fx::from_double<27>(rad, c));
}
// The angle the fixed drive works with, in radians (what the double twin must see).
double radians(fx::Angle a) { return static_cast<double>(a.turns_u32) * (2.0 * 3.14159265358979323846 / 4294967296.0); }

fc::MotorModel<double> motor_d() {
  const fc::MotorModel<float> f;
  return {f.R_ohm, f.L_H, f.Lz_H, f.psi_Wb, f.J_kgm2, f.B_Nms, f.pole_pairs};
}

fc::PreviewGains<double> preview_d() {
  const fc::PreviewGains<float>& g = fc::generated::kPreviewGainsDefault;
  fc::PreviewGains<double> o{};
  o.slow_period_s = g.slow_period_s;
  o.preview_steps = g.preview_steps;
  for (int r = 0; r < 2; ++r) {
    for (int k = 0; k < 2; ++k) o.Fe[r][k] = g.Fe[r][k];
    for (int k = 0; k < 3; ++k) o.Fz[r][k] = g.Fz[r][k];
    for (std::size_t j = 0; j < fc::kMaxPreviewSteps; ++j)
      for (int k = 0; k < 2; ++k) o.Fp[j][r][k] = g.Fp[j][r][k];
  }
  return o;
}

template <typename G>
fc::PasmcGains<double> pasmc_d(const G& g) {
  return {g.alpha1, g.alpha2, g.lambda2, g.k1, g.k2, g.layer1_A, g.layer2_rad_s2, g.k_eps1, g.k_eps2,
          g.k_gam1, g.k_gam2, g.eps1_max, g.eps2_max, g.gam1_max, g.gam2_max, g.em2_max_rad_s};
}

constexpr double kTf = 50e-6;

}  // namespace

// Acc::add with a shift above 31 (x 2^s can pass 2^63) against the exact sum in 128
// bits, held at the int64 ends the way add_held holds it: an addend beyond int64 whose
// sum with the accumulator is in range is added exactly (a sum of the other sign brings
// it back), one whose sum is beyond is held at that end and counted once.
template <int Fp, int F>
void check_wide_adds(std::mt19937_64& rng) {
  __extension__ typedef __int128 Wide;
  const Wide lo = INT64_MIN, hi = INT64_MAX;
  std::uniform_int_distribution<std::int32_t> any(INT32_MIN + 1, INT32_MAX);
  constexpr int s = Fp - F;
  const std::int32_t near = static_cast<std::int32_t>(std::min<std::int64_t>(INT32_MAX, (INT64_MAX >> (s - 1)) + 2));
  std::uniform_int_distribution<std::int32_t> edge(-near, near);
  for (int run = 0; run < 2000; ++run) {
    fx::Acc<Fp> a;
    fx::SatCounter c;
    Wide ref = 0;
    std::uint32_t held = 0;
    for (int k = 0; k < 8; ++k) {
      const std::int32_t r = (k % 2 == 0) ? edge(rng) : any(rng);
      const Wide exact = ref + static_cast<Wide>(r) * (static_cast<Wide>(1) << s);
      if (exact > hi || exact < lo) {
        ref = exact > hi ? hi : lo;
        ++held;
      } else {
        ref = exact;
      }
      a.add(fx::Fixed<F>::from_raw(r), c);
      ASSERT_EQ(static_cast<Wide>(a.raw()), ref) << "Fp " << Fp << " F " << F << " run " << run << " add " << k;
      ASSERT_EQ(c.saturated, held) << "Fp " << Fp << " F " << F << " run " << run << " add " << k;
    }
  }
}

TEST(FixedStages, AccWideAddsEqualTheExactHeldSum) {
  std::mt19937_64 rng(20261222);
  check_wide_adds<62, 0>(rng);   // s = 62: |x| >= 2 is beyond int64
  check_wide_adds<60, 10>(rng);  // s = 50
  check_wide_adds<54, 20>(rng);  // s = 34
  check_wide_adds<50, 18>(rng);  // s = 32
  // the case that was wrong: -2^62 + 2 * 2^62 = 2^62, in range, was held at 2^63 - 1
  fx::Acc<62> a;
  fx::SatCounter c;
  a.add(fx::Fixed<0>::from_raw(-1), c).add(fx::Fixed<0>::from_raw(2), c);
  EXPECT_EQ(a.raw(), std::int64_t{1} << 62);
  EXPECT_EQ(c.saturated, 0U);
}

// VSD + Park: one rounding to Q24 per VSD component (<= 3e-8 A), the Q30 sin/cos
// (<= 2e-9 each, times |i| <= 256 A) and the Park rounding: < 1e-6 A.
TEST(FixedStages, VsdAndParkMatchDouble) {
  std::mt19937 rng(10);
  std::uniform_real_distribution<double> cur(-100.0, 100.0), ang(0.0, 6.283185307179586);
  double worst = 0.0;
  for (int n = 0; n < 20000; ++n) {
    double ph[6];
    fx::Amp phq[6];
    for (int k = 0; k < 6; ++k) {
      phq[k] = q<24>(cur(rng));
      ph[k] = d(phq[k]);
    }
    const fx::Angle th = angle_of(ang(rng));
    fx::SatCounter c;
    fx::Amp a, b, x, y;
    fx::FixedDrive::vsd(phq, a, b, x, y, c);
    const fx::FixedDrive::Dq dq = fx::FixedDrive::park(a, b, fx::sin_cos(th), c);
    const fc::Vsd<double> v = fc::vsd_from_phases(ph);
    const fc::Dq<double> r = fc::park(v.alpha, v.beta, fc::SinCos<double>{std::sin(radians(th)), std::cos(radians(th))});
    ASSERT_TRUE(c.clean());
    for (double e : {d(a) - v.alpha, d(b) - v.beta, d(x) - v.x, d(y) - v.y, d(dq.d) - r.d, d(dq.q) - r.q})
      worst = std::max(worst, std::fabs(e));
  }
  std::printf("VSD/Park: largest |fixed - double| = %.3g A\n", worst);
  EXPECT_LT(worst, 1e-6);
}

// Pump map per unit: q in Q30 (9.3e-10 of the 1e-3 m^3/s base), dp Q29, sqrt Q30,
// times Qb/disp = 606 rad/s in Q21: a few LSB of Q30 times 606 = < 1e-5 rad/s.
// Except where dp = Po - Pi changes sign (8.9 L/min): sqrt is not Lipschitz at 0,
// and one LSB of dp (1.9e-9) becomes k_leak sqrt(2 LSB) Qb/disp = 4.4e-3 rad/s.
// The VSD's grouped sums (fixed_drive.hpp: A, B, C, D, each pair of equal
// coefficients summed once) against the 24-product form of the coefficient tables in
// 128 bits, rounded the same way, at the extremes of the int32 range (every phase at
// INT32_MIN, INT32_MAX, 0, +-1 in all 5^6 combinations: the bound 1.25 2^62 of the
// comment is reached there) and on random currents. Also proves no partial sum
// overflows: under UBSan (host-debug) an overflow fails the run.
TEST(FixedStages, VsdGroupedSumsEqualTheTableForm) {
  __extension__ typedef __int128 Int128;  // __extension__: no -Wpedantic warning on the GCC type
  const auto reference = [](const fx::Amp (&ph)[fc::kPhases], const fx::Fixed<31>(&k)[fc::kPhases]) {
    Int128 sum = 0;
    for (int i = 0; i < fc::kPhases; ++i) sum += Int128{k[i].raw()} * ph[i].raw();
    const Int128 r = (sum + (Int128{1} << 30)) >> 31;  // ties up: floor(sum 2^-31 + 1/2)
    return r > INT32_MAX ? INT32_MAX : (r < INT32_MIN ? INT32_MIN : static_cast<std::int32_t>(r));
  };
  const std::int32_t edges[] = {INT32_MIN, INT32_MAX, 0, 1, -1};
  long cases = 0;
  const auto check = [&](const fx::Amp (&ph)[fc::kPhases]) {
    fx::Amp a, b, x, y;
    fx::SatCounter c;
    fx::FixedDrive::vsd(ph, a, b, x, y, c);
    ASSERT_EQ(a.raw(), reference(ph, fx::FixedDrive::kCos1_3));
    ASSERT_EQ(b.raw(), reference(ph, fx::FixedDrive::kSin1_3));
    ASSERT_EQ(x.raw(), reference(ph, fx::FixedDrive::kCos5_3));
    ASSERT_EQ(y.raw(), reference(ph, fx::FixedDrive::kSin5_3));
    ++cases;
  };
  for (int combo = 0; combo < 5 * 5 * 5 * 5 * 5 * 5; ++combo) {
    fx::Amp ph[fc::kPhases];
    int rest = combo;
    for (int i = 0; i < fc::kPhases; ++i, rest /= 5) ph[i] = fx::Amp::from_raw(edges[rest % 5]);
    check(ph);
  }
  std::mt19937 rng(0x75DU);
  for (int n = 0; n < 200000; ++n) {
    fx::Amp ph[fc::kPhases];
    for (auto& p : ph) p = fx::Amp::from_raw(static_cast<std::int32_t>(rng()) >> (n % 8));
    check(ph);
  }
  EXPECT_GT(cases, 200000);
}

// Park with plain int64 sums (FixedDrive::park) against the held Acc<54> form, with
// sin/cos from sin_cos at the quadrant angles (|s|, |c| = 2^30, the extremes of its
// range), either side of them and at random angles, the currents at every int32 edge:
// equal results and counts. Under UBSan (host-debug) an overflow fails the run.
TEST(FixedStages, ParkPlainSumsEqualTheHeldForm) {
  const std::int32_t edges[] = {INT32_MIN, INT32_MIN + 1, -1, 0, 1, INT32_MAX - 1, INT32_MAX};
  std::vector<std::uint32_t> angles;
  for (std::uint32_t k = 0; k < 8; ++k) {
    const std::uint32_t a = k * 0x20000000U;
    angles.insert(angles.end(), {a, a + 1U, a - 1U});
  }
  std::mt19937 rng(0xDA7U);
  for (int n = 0; n < 2000; ++n) angles.push_back(static_cast<std::uint32_t>(rng()));
  long cases = 0;
  for (const std::uint32_t turns : angles) {
    const fx::SinCosQ30 th = fx::sin_cos(fx::Angle{turns});
    for (const std::int32_t a : edges) {
      for (const std::int32_t b : edges) {
        fx::SatCounter c_new;
        fx::SatCounter c_old;
        const fx::FixedDrive::Dq got = fx::FixedDrive::park(fx::Amp::from_raw(a), fx::Amp::from_raw(b), th, c_new);
        fx::Acc<54> d;
        fx::Acc<54> q;
        d.mac(fx::Amp::from_raw(a), th.c, c_old).mac(fx::Amp::from_raw(b), th.s, c_old);
        q.msub(fx::Amp::from_raw(a), th.s, c_old).mac(fx::Amp::from_raw(b), th.c, c_old);
        ASSERT_EQ(got.d.raw(), d.result<24>(c_old).raw()) << turns << " " << a << " " << b;
        ASSERT_EQ(got.q.raw(), q.result<24>(c_old).raw()) << turns << " " << a << " " << b;
        ASSERT_EQ(c_new.saturated, c_old.saturated) << turns << " " << a << " " << b;
        ++cases;
      }
    }
  }
  EXPECT_GT(cases, 90000);
}

TEST(FixedStages, PumpMapMatchesDouble) {
  const fc::PumpModel<float> pf;
  const fc::PumpModel<double> pd{pf.displacement_m3_rad, pf.Cd, pf.rho_kg_m3, pf.At_m2, pf.Ao_m2, pf.Pt_Pa, pf.Pi_Pa};
  const fc::FlowToSpeed<double> md(pd);
  fx::SatCounter cfg;
  fx::FixedFlowToSpeed mq;
  mq.configure(pf, cfg);
  ASSERT_TRUE(cfg.clean());
  double worst = 0.0, worst_root = 0.0;
  for (double lpm = 0.0; lpm <= 110.0; lpm += 0.001) {
    const fx::Flow f = q<40>(lpm / 6e4);
    fx::SatCounter c;
    const double w = d(mq.speed_rad_s(f, c));
    ASSERT_TRUE(c.clean()) << lpm;
    const double e = std::fabs(w - md.speed_rad_s(d(f)));
    double& into = std::fabs(lpm - 8.9) < 0.5 ? worst_root : worst;
    into = std::max(into, e);
  }
  std::printf("pump map: largest |fixed - double| = %.3g rad/s (%.3g within 0.5 L/min of dp = 0)\n", worst,
              worst_root);
  EXPECT_LT(worst, 1e-5);
  EXPECT_LT(worst_root, 4.4e-3);
}

// Observer over 0.5 s (1e4 steps) of an accelerating shaft with a load step:
// its states are integrators, so roundings (1/2 LSB each, 5 per step) add up;
// the double twin's gains are the fixed drive's gains (l_theta Q31, l_omega Q19,
// l_dist Q11 relative 1e-9 or better). Bound: 1e-3 rad/s, 0.1 rad/s^2.
TEST(FixedStages, ObserverTracksItsDoubleTwin) {
  const fc::MotorModel<double> m = motor_d();
  const double pole = fc::exp_of(-2.0 * 3.14159265358979323846 * 200.0 * kTf);
  fc::SpeedObserver<double> od;
  od.configure(pole, kTf);
  fx::SatCounter cfg;
  fx::FixedSpeedObserver oq;
  oq.configure(pole, kTf, cfg);
  const fx::FixedMotor mq = fx::make_fixed_motor(fc::MotorModel<float>{}, kTf, cfg);
  ASSERT_TRUE(cfg.clean());
  double theta = 1.0, omega = 300.0;
  od.reset(theta, omega, 0.0);
  oq.reset(angle_of(theta), q<20>(omega), fx::Accel::zero());
  double worst_w = 0.0, worst_a = 0.0;
  fx::SatCounter c;
  for (int k = 0; k < 10000; ++k) {
    const double load = k < 5000 ? 0.0 : -2000.0;  // rad/s^2
    const double known = 1500.0;
    omega += (known + load) * kTf;
    theta += omega * kTf;
    const fx::Angle th = angle_of(std::fmod(theta, 2.0 * 3.14159265358979323846));
    const fx::Accel kq = q<15>(known);
    const fc::MechanicalEstimate<double> ed = od.update(radians(th), d(kq), m);
    const fx::FixedMech eq = oq.update(th, kq, mq, c);
    worst_w = std::max(worst_w, std::fabs(d(eq.omega_rad_s) - ed.omega_rad_s));
    worst_a = std::max(worst_a, std::fabs(d(eq.accel_rad_s2) - ed.accel_rad_s2));
  }
  ASSERT_TRUE(c.clean());
  std::printf("observer: largest |fixed - double| speed %.3g rad/s, acceleration %.3g rad/s^2\n", worst_w, worst_a);
  EXPECT_LT(worst_w, 1e-3);
  EXPECT_LT(worst_a, 0.1);
}

// Feedback-linearisation terms: F1 in Q12 (LSB 2.4e-4 A/s), F2 in Q1 (LSB 0.5
// rad/s^3) with its coefficients in Q9/Q13/Q19 and omega id in Q14: bound 1e-3 A/s
// and 2 rad/s^3 (of up to 2e8).
TEST(FixedStages, FeedbackLinearisationTermsMatchDouble) {
  const fc::MotorModel<double> m = motor_d();
  fx::SatCounter cfg;
  const fx::FixedMotor mq = fx::make_fixed_motor(fc::MotorModel<float>{}, kTf, cfg);
  ASSERT_TRUE(cfg.clean());
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> cur(-60.0, 60.0), spd(-1100.0, 1100.0);
  double w1 = 0.0, w2 = 0.0;
  for (int n = 0; n < 20000; ++n) {
    const fx::Amp id = q<24>(cur(rng)), iq = q<24>(cur(rng));
    const fx::Speed w = q<20>(spd(rng));
    fx::SatCounter c;
    const fx::FixedFl f = fx::fl_terms_fixed(mq, id, iq, w, c);
    const fc::FlTerms<double> r = fc::fl_terms(m, d(id), d(iq), d(w));
    ASSERT_TRUE(c.clean());
    w1 = std::max(w1, std::fabs(d(f.F1) - r.F1));
    w2 = std::max(w2, std::fabs(d(f.F2) - r.F2));
  }
  std::printf("FL terms: largest |fixed - double| F1 %.3g A/s, F2 %.3g rad/s^3\n", w1, w2);
  EXPECT_LT(w1, 1e-3);
  EXPECT_LT(w2, 2.0);
}

// PASMC fast loop, 2000 steps (0.1 s) from the same state on the same inputs
// (a machine near the rated point with a slowly varying error), the slow loop
// every 10th step on a ramping reference: the voltages within 5 mV (the
// voltage LSB is 1e-6 V; the states integrate roundings of 1/2 LSB per step).
TEST(FixedStages, PasmcTracksItsDoubleTwin) {
  const fc::MotorModel<double> m = motor_d();
  const fc::DriveConfig<float> cf;
  fc::Pasmc<double> pd;
  pd.configure(m, preview_d(), pasmc_d(cf.pasmc), kTf, 10);
  fx::SatCounter cfg;
  fx::FixedPasmc pq;
  pq.configure(fc::generated::kPreviewGainsDefault, cf.pasmc, kTf, 10, cfg);
  const fx::FixedMotor mq = fx::make_fixed_motor(cf.motor, kTf, cfg);
  ASSERT_TRUE(cfg.clean());
  pd.reset(-8.0, 628.0, 0.0);
  pq.reset(q<24>(-8.0), q<20>(628.0), fx::Accel::zero());
  fx::SatCounter c;
  double worst = 0.0;
  for (int k = 0; k < 2000; ++k) {
    const double t = k * kTf;
    fx::FixedFastInputs iq{};
    iq.id_A = q<24>(-8.0 + 0.3 * std::sin(300.0 * t));
    iq.iq_A = q<24>(23.0 + 2.0 * std::sin(200.0 * t));
    iq.mech = {fx::Angle{}, q<20>(628.0 + 1.5 * std::sin(100.0 * t)), q<15>(150.0 * std::cos(100.0 * t)),
               q<24>(13.0)};
    iq.u_limit_V = q<20>(150.0);
    iq.iq_limit_A = q<24>(58.0);
    fc::FastInputs<double> id{d(iq.id_A), d(iq.iq_A),
                              {0.0, d(iq.mech.omega_rad_s), d(iq.mech.accel_rad_s2), d(iq.mech.load_torque_Nm)},
                              d(iq.u_limit_V), d(iq.iq_limit_A)};
    const fx::Ohm weL = fx::mul<26>(mq.pL, iq.mech.omega_rad_s, c);
    const fx::FixedVoltageCommand uq = pq.fast_step(mq, iq, weL, c);
    const fc::VoltageCommand<double> ud = pd.fast_step(id);
    worst = std::max({worst, std::fabs(d(uq.ud_V) - ud.ud_V), std::fabs(d(uq.uq_V) - ud.uq_V)});
    ASSERT_EQ(uq.limited, ud.limited) << k;
    if (k % 10 == 9) {
      fc::ReferenceWindow<double> wd{};
      fx::FixedReferenceWindow wq{};
      wd.steps = wq.steps = 4;
      for (std::size_t j = 0; j <= 4; ++j) {
        wq.omega_rad_s[j] = q<20>(628.0 + 20.0 * (t + 5e-4 * static_cast<double>(j)));
        wd.omega_rad_s[j] = d(wq.omega_rad_s[j]);
      }
      pd.slow_step(wd, -8.0);
      pq.slow_step(wq, q<24>(-8.0), c);
    }
  }
  ASSERT_TRUE(c.clean());
  std::printf("PASMC: largest |fixed - double| voltage %.3g V over 2000 steps\n", worst);
  EXPECT_LT(worst, 5e-3);
}

// SMC and PI, one step each at random states (the same inputs): voltages within
// 1e-4 V (SMC: F and the switching terms in Q12 / Q1 times L or 1/G22; PI: gains
// Q24/Q36, voltages Q20). Inputs stay off the sign() discontinuity of SMC by
// more than the rounding of s1, s2.
TEST(FixedStages, SmcAndPiStepsMatchDouble) {
  const fc::MotorModel<double> m = motor_d();
  const fc::DriveConfig<float> cf;
  fx::SatCounter cfg;
  const fx::FixedMotor mq = fx::make_fixed_motor(cf.motor, kTf, cfg);
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> cur(-40.0, 40.0), spd(100.0, 1000.0), acc(-3000.0, 3000.0);
  double ws = 0.0, wp = 0.0;
  for (int n = 0; n < 5000; ++n) {
    fx::FixedFastInputs iq{};
    iq.id_A = q<24>(cur(rng) * 0.3);
    iq.iq_A = q<24>(cur(rng));
    iq.mech = {fx::Angle{}, q<20>(spd(rng)), q<15>(acc(rng)), q<24>(5.0)};
    iq.u_limit_V = q<20>(1500.0);  // unlimited: the laws themselves
    iq.iq_limit_A = q<24>(60.0);
    const fc::FastInputs<double> id{d(iq.id_A), d(iq.iq_A),
                                    {0.0, d(iq.mech.omega_rad_s), d(iq.mech.accel_rad_s2), d(iq.mech.load_torque_Nm)},
                                    d(iq.u_limit_V), d(iq.iq_limit_A)};
    const fx::Amp idr = q<24>(-2.0);
    const fx::Speed wr = q<20>(d(iq.mech.omega_rad_s) + 3.0);
    const fx::Accel ar = q<15>(100.0);
    const fx::Jerk jr = q<1>(1e4);
    fc::Smc<double> sd;
    fc::SmcGains<double> sg{cf.smc.beta1, cf.smc.beta2, cf.smc.rho1, cf.smc.rho2, cf.smc.eta1, cf.smc.eta2, 0.0, 0.0};
    sd.configure(m, sg, kTf);
    sd.reset();
    fx::FixedSmc sq;
    sq.configure(cf.smc, kTf, cfg);
    sq.reset();
    fx::SatCounter c;
    const fx::Ohm weL = fx::mul<26>(mq.pL, iq.mech.omega_rad_s, c);
    const fx::FixedVoltageCommand uq = sq.fast_step(mq, iq, weL, idr, wr, ar, jr, c);
    const fc::VoltageCommand<double> ud =
        sd.fast_step(id, fc::SmcReference<double>{d(idr), 0.0, d(wr), d(ar), d(jr)});
    if (std::fabs(sd.s1()) > 1e-6 && std::fabs(sd.s2()) > 1e-2) {
      ws = std::max({ws, std::fabs(d(uq.ud_V) - ud.ud_V), std::fabs(d(uq.uq_V) - ud.uq_V)});
    }
    fc::CascadedPi<double> pd;
    pd.configure(fc::PiGains<double>{cf.pi.speed_kp_A_s_rad, cf.pi.speed_ki_A_rad, cf.pi.current_kp_pu,
                                     cf.pi.current_ki_pu},
                 kTf, 10 * kTf);
    fx::FixedCascadedPi pq;
    pq.configure(cf.pi, kTf, 10 * kTf, cfg);
    pd.reset(10.0, 5.0, 100.0);
    pq.reset(q<24>(10.0), q<20>(5.0), q<20>(100.0));
    pd.slow_step(d(wr), d(iq.mech.omega_rad_s), 60.0);
    pq.slow_step(wr, iq.mech.omega_rad_s, q<24>(60.0), c);
    const fx::Volt vdc = q<20>(270.0);
    const fc::VoltageCommand<double> pu = pd.fast_step(id, d(idr), 270.0);
    const fx::FixedVoltageCommand pqu = pq.fast_step(iq, idr, vdc, c);
    wp = std::max({wp, std::fabs(d(pqu.ud_V) - pu.ud_V), std::fabs(d(pqu.uq_V) - pu.uq_V)});
    ASSERT_TRUE(c.clean());
  }
  ASSERT_TRUE(cfg.clean());
  std::printf("SMC: largest |fixed - double| %.3g V; PI: %.3g V\n", ws, wp);
  EXPECT_LT(ws, 1e-4);
  EXPECT_LT(wp, 1e-4);
}

// Field weakening (slow loop): the quadratic's b in Q16, c in Q12, the root of
// the Q32 discriminant, one division: id within 1e-5 A of double over the speed
// range with and without the voltage problem.
TEST(FixedStages, FieldWeakeningMatchesDouble) {
  const fc::MotorModel<double> m = motor_d();
  const fc::DriveConfig<float> cf;
  const fc::DriveLimits<double> ld{cf.limits.current_max_A, cf.limits.id_fw_min_A, cf.limits.modulation_margin,
                                   cf.limits.fw_voltage_fraction, cf.limits.xy_voltage_max_V};
  fx::SatCounter cfg;
  const fx::FixedMotor mq = fx::make_fixed_motor(cf.motor, kTf, cfg);
  fx::FixedFieldWeakening fq;
  fq.configure(cf.limits, cf.fw, 5e-4, cfg);
  ASSERT_TRUE(cfg.clean());
  double worst = 0.0;
  int weakened = 0;
  for (double w = 0.0; w <= 1100.0; w += 0.5) {
    for (double iq : {0.0, 10.0, 23.0, 45.0}) {
      fc::FieldWeakening<double> fd;
      fd.reset();
      fq.reset();
      fx::SatCounter c;
      const double vlim = 152.77;
      const double a = fd.update(m, ld, fc::FieldWeakening<double>::Gains{}, d(q<20>(w)), d(q<24>(iq)), 0.0,
                                 d(q<20>(vlim)), 0.0);
      const double b = d(fq.update(mq, q<20>(w), q<24>(iq), fx::Volt::zero(), q<20>(vlim), false, c));
      ASSERT_TRUE(c.clean()) << w << " " << iq;
      worst = std::max(worst, std::fabs(a - b));
      if (a < -0.1) ++weakened;
    }
  }
  std::printf("field weakening: largest |fixed - double| %.3g A (%d points weakened)\n", worst, weakened);
  EXPECT_GT(weakened, 100);  // the test reaches the weakening branch
  EXPECT_LT(worst, 1e-5);
}

// SVPWM: duties Q30 from voltages Q20 and 1/vdc in Q36: within 1e-8 of double.
TEST(FixedStages, SvpwmMatchesDouble) {
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> v(-140.0, 140.0);
  double worst = 0.0;
  int clamped = 0;
  for (int n = 0; n < 20000; ++n) {
    fx::Volt vq[6];
    double vd[6];
    for (int k = 0; k < 6; ++k) {
      vq[k] = q<20>(v(rng));
      vd[k] = d(vq[k]);
    }
    fx::Unit dq[6];
    double dd[6];
    fx::SatCounter c;
    const bool cq = fx::FixedDrive::svpwm(vq, q<20>(270.0), dq, c);
    const bool cd = fc::svpwm_duties(vd, d(q<20>(270.0)), dd);
    ASSERT_TRUE(c.clean());
    ASSERT_EQ(cq, cd);
    clamped += cq ? 1 : 0;
    for (int k = 0; k < 6; ++k) worst = std::max(worst, std::fabs(d(dq[k]) - dd[k]));
  }
  std::printf("SVPWM: largest |fixed - double| duty %.3g (%d of 20000 clamped)\n", worst, clamped);
  EXPECT_LT(worst, 1e-8);
}

namespace {

// The SVPWM as it was before its stage-output saturation (docs/fixed_point.md "Cost of
// the step"): every operation saturating and counted. The stage must give the same
// duties and the same clamp flag at every input.
bool svpwm_per_operation(const fx::Volt (&v)[6], fx::Volt vdc, fx::Unit (&duty)[6], fx::SatCounter& c) {
  namespace dt = fx::detail;
  fx::Fixed<36> inv_vdc = fx::Fixed<36>::zero();
  if (vdc.raw() <= 0) {
    dt::bump(c.div_by_zero);
  } else {
    const std::uint64_t q = dt::recip_q56_round(static_cast<std::uint32_t>(vdc.raw()));
    inv_vdc = fx::Fixed<36>::from_raw(dt::from_sign_magnitude(false, q, c));
  }
  bool clamped = false;
  for (int set = 0; set < 2; ++set) {
    const int b = 3 * set;
    fx::Volt vmax = v[b];
    fx::Volt vmin = v[b];
    for (int k = 1; k < 3; ++k) {
      vmax = fx::max(vmax, v[b + k]);
      vmin = fx::min(vmin, v[b + k]);
    }
    const std::int64_t sum = std::int64_t{vmax.raw()} + vmin.raw();
    const fx::Volt offset = fx::Volt::from_raw(dt::round_shift_c<1>(-sum, c));
    for (int k = 0; k < 3; ++k) {
      const fx::Unit d = fx::add(fx::Unit::from_raw(1 << 29), fx::mul<30>(fx::add(v[b + k], offset, c), inv_vdc, c), c);
      const fx::Unit dc = fx::clamp(d, fx::Unit::zero(), fx::Unit::from_raw(1 << 30));
      clamped = clamped || (dc != d);
      duty[b + k] = dc;
    }
  }
  return clamped;
}

}  // namespace

// Per-stage range proof of the SVPWM (the comment at FixedDrive::svpwm): at every
// combination of edge values per three-phase set and bus voltages from 0 to INT32_MAX,
// the duties and the clamp flag equal the per-operation form's, the division by zero is
// counted the same, and `saturated` is counted exactly when some phase's exact duty
// 1/2 + (v + offset)/vdc (in long double, from the same rounded offset) leaves int32.
// Run under UBSan (host-debug, label firmware): no operation overflows.
TEST(FixedStages, SvpwmEqualsThePerOperationForm) {
  // +-2^25, +-2^26: with the 270 V bus (1/vdc odd in Q36) a set (-2^26, 0, 0) puts
  // v + offset = -2^25 and +2^25, exact ties of the duty's rounding on both sides
  const std::int32_t edges[] = {INT32_MIN, INT32_MIN + 1, -(1 << 30), -(1 << 26), -(1 << 25), -1, 0, 1,
                                (1 << 25), (1 << 26), (1 << 30), INT32_MAX - 1, INT32_MAX};
  const std::int32_t buses[] = {INT32_MIN, -1, 0, 1, 2, 1 << 20, (1 << 25), (1 << 25) + 1, 270 << 20, INT32_MAX};
  std::mt19937 rng(29);
  std::uniform_int_distribution<std::int32_t> any(INT32_MIN, INT32_MAX);
  long cases = 0;
  long counted = 0;
  for (const std::int32_t bus : buses) {
    for (const std::int32_t a : edges) {
      for (const std::int32_t b : edges) {
        for (const std::int32_t e : edges) {
          fx::Volt v[6] = {fx::Volt::from_raw(a), fx::Volt::from_raw(b), fx::Volt::from_raw(e),
                           fx::Volt::from_raw(any(rng)), fx::Volt::from_raw(any(rng) >> 12), fx::Volt::from_raw(e)};
          fx::Unit d_new[6];
          fx::Unit d_old[6];
          fx::SatCounter c_new;
          fx::SatCounter c_old;
          const bool k_new = fx::FixedDrive::svpwm(v, fx::Volt::from_raw(bus), d_new, c_new);
          const bool k_old = svpwm_per_operation(v, fx::Volt::from_raw(bus), d_old, c_old);
          ASSERT_EQ(k_new, k_old) << bus << " " << a << " " << b << " " << e;
          for (int k = 0; k < 6; ++k) ASSERT_EQ(d_new[k].raw(), d_old[k].raw()) << k << " " << bus << " " << a << " " << b << " " << e;
          ASSERT_EQ(c_new.div_by_zero, c_old.div_by_zero);
          // the expected count from the exact values (the reciprocal's own saturation counted too)
          std::uint64_t expected = 0;
          long double inv = 0.0L;
          if (bus > 0) {
            const std::uint64_t q = fx::detail::recip_q56_round(static_cast<std::uint32_t>(bus));
            if (q > 0x7FFFFFFFU) ++expected;
            inv = static_cast<long double>(std::min<std::uint64_t>(q, 0x7FFFFFFFU));
          }
          for (int set = 0; set < 2; ++set) {
            const std::int64_t vmax = std::max({v[3 * set].raw(), v[3 * set + 1].raw(), v[3 * set + 2].raw()});
            const std::int64_t vmin = std::min({v[3 * set].raw(), v[3 * set + 1].raw(), v[3 * set + 2].raw()});
            fx::SatCounter scratch;
            const std::int64_t offset = fx::detail::round_shift_c<1>(-(vmax + vmin), scratch);
            expected += scratch.saturated;
            for (int k = 0; k < 3; ++k) {
              const long double exact =
                  536870912.0L + static_cast<long double>(v[3 * set + k].raw() + offset) * inv / 67108864.0L;
              if (exact <= -2147483648.5L || exact >= 2147483647.5L) ++expected;  // round(exact) outside int32
            }
          }
          ASSERT_EQ(c_new.saturated, expected) << bus << " " << a << " " << b << " " << e;
          counted += c_new.saturated > 0 ? 1 : 0;
          ++cases;
        }
      }
    }
  }
  std::printf("SVPWM stage form: %ld edge cases equal to the per-operation form, %ld with a count\n", cases, counted);
  EXPECT_GT(counted, 0);
}

// The PASMC's acceleration bounds with the shared part formed once
// (FixedPasmc::accel_bounds) against the two three-term held sums of the form before
// (Kt/J iq_limit first, then -B/J ym2, then -T/J), at every edge combination of the
// three constants and the three signals (7^6, the all-INT32_MIN products of +2^62
// among them) and on random values: the Q14 results are equal, and whenever a held
// add differs, both results are saturated and counted. Under UBSan (host-debug) an
// overflow of a sum fails the run.
TEST(FixedStages, PasmcAccelBoundsEqualTheThreeTermSums) {
  const std::int32_t edges[] = {INT32_MIN, INT32_MIN + 1, -(1 << 30), 0, 1 << 30, INT32_MAX - 1, INT32_MAX};
  const auto three_term = [](const fx::FixedMotor& m, fx::Amp iq_limit, fx::Speed ym2, fx::Torque load, fx::SatCounter& c) {
    fx::Acc<44> hi;
    hi.mac(m.kt_over_J, iq_limit, c).msub(m.B_over_J, ym2, c).msub(m.inv_J, load, c);
    fx::Acc<44> lo;
    lo.msub(m.kt_over_J, iq_limit, c).msub(m.B_over_J, ym2, c).msub(m.inv_J, load, c);
    return fx::FixedPasmc::AccelBounds{lo.result<14>(c), hi.result<14>(c)};
  };
  long cases = 0;
  long saturated = 0;
  const auto check = [&](std::int32_t kt, std::int32_t b, std::int32_t inv_j, std::int32_t iq, std::int32_t w,
                         std::int32_t t) {
    fx::FixedMotor m{};
    m.kt_over_J = fx::Fixed<20>::from_raw(kt);
    m.B_over_J = fx::Fixed<24>::from_raw(b);
    m.inv_J = fx::Fixed<20>::from_raw(inv_j);
    fx::SatCounter c_new;
    fx::SatCounter c_old;
    const auto got = fx::FixedPasmc::accel_bounds(m, fx::Amp::from_raw(iq), fx::Speed::from_raw(w),
                                                  fx::Torque::from_raw(t), c_new);
    const auto want = three_term(m, fx::Amp::from_raw(iq), fx::Speed::from_raw(w), fx::Torque::from_raw(t), c_old);
    ASSERT_EQ(got.hi.raw(), want.hi.raw()) << kt << " " << b << " " << inv_j << " " << iq << " " << w << " " << t;
    ASSERT_EQ(got.lo.raw(), want.lo.raw()) << kt << " " << b << " " << inv_j << " " << iq << " " << w << " " << t;
    ASSERT_EQ(c_new.saturated == 0U, c_old.saturated == 0U) << kt << " " << b << " " << inv_j << " " << iq;
    ++cases;
    saturated += c_new.saturated > 0U ? 1 : 0;
  };
  for (int combo = 0; combo < 7 * 7 * 7 * 7 * 7 * 7; ++combo) {
    std::int32_t v[6];
    int rest = combo;
    for (int i = 0; i < 6; ++i, rest /= 7) v[i] = edges[rest % 7];
    check(v[0], v[1], v[2], v[3], v[4], v[5]);
  }
  std::mt19937 rng(0xACCU);
  for (int n = 0; n < 200000; ++n) {
    std::int32_t v[6];
    for (auto& x : v) x = static_cast<std::int32_t>(rng()) >> (rng() % 24);
    check(v[0], v[1], v[2], v[3], v[4], v[5]);
  }
  std::printf("PASMC acceleration bounds: %ld cases equal to the three-term sums, %ld saturated\n", cases, saturated);
  EXPECT_GT(saturated, 0);
}

// Reference shaping and window (slow loop): the filter in Q31 x Q40, the pump
// map, derivatives by 1/Ts in Q20 and 1/Ts^2 in Q8: speeds within 1e-5 rad/s,
// the first derivative within 0.05 rad/s^2, the second within 100 rad/s^3.
TEST(FixedStages, ReferenceWindowMatchesDouble) {
  const fc::PumpModel<float> pf;
  const fc::PumpModel<double> pd{pf.displacement_m3_rad, pf.Cd, pf.rho_kg_m3, pf.At_m2, pf.Ao_m2, pf.Pt_Pa, pf.Pi_Pa};
  const double ts = 5e-4, pole = fc::exp_of(-ts / 0.01);
  fc::FlowReference<double> rd;
  rd.configure(4, 5, pole, ts, fc::FlowToSpeed<double>(pd), 4);
  fx::SatCounter cfg;
  fx::FixedFlowToSpeed mq;
  mq.configure(pf, cfg);
  fx::FixedFlowReference rq;
  rq.configure(4, 5, pole, ts, mq, 4, cfg);
  ASSERT_TRUE(cfg.clean());
  rd.reset(20.0 / 6e4);
  rq.reset(q<40>(20.0 / 6e4));
  double ww = 0.0, wd1 = 0.0, wd2 = 0.0;
  fx::SatCounter c;
  for (int k = 0; k < 400; ++k) {
    const fx::Flow f = q<40>((k < 20 ? 20.0 : 56.0) / 6e4);
    rd.push(d(f));
    rq.push(f, c);
    fc::ReferenceWindow<double> wdw{};
    fx::FixedReferenceWindow wqw{};
    rd.window(wdw);
    rq.window(wqw, c);
    for (std::size_t j = 0; j <= 4; ++j) ww = std::max(ww, std::fabs(d(wqw.omega_rad_s[j]) - wdw.omega_rad_s[j]));
    wd1 = std::max(wd1, std::fabs(d(wqw.omega_dot_rad_s2) - wdw.omega_dot_rad_s2));
    wd2 = std::max(wd2, std::fabs(d(wqw.omega_ddot_rad_s3) - wdw.omega_ddot_rad_s3));
  }
  ASSERT_TRUE(c.clean());
  std::printf("reference: largest |fixed - double| speed %.3g rad/s, d/dt %.3g rad/s^2, d2/dt2 %.3g rad/s^3\n", ww, wd1,
              wd2);
  EXPECT_LT(ww, 1e-5);
  EXPECT_LT(wd1, 0.05);
  EXPECT_LT(wd2, 100.0);
}

// The counters count in the stage where the event happens.
TEST(FixedCounters, EventsAreCountedInTheirStage) {
  fx::FixedDriveFloat d;
  d.configure(fc::DriveConfig<float>{});
  EXPECT_TRUE(d.fixed().counters().config.clean());
  fc::SensorInputs<float> s{{10.0F, -5.0F, -5.0F, 10.0F, -5.0F, -5.0F}, 0.5F, 270.0F, 20.0F / 6e4F};
  d.reset_steady(20.0F / 6e4F, s);
  fc::DriveOutput<float> o{};
  d.step(s, fc::DriveCommand<float>{20.0F / 6e4F, true}, o);
  EXPECT_EQ(d.fixed().counters().total(), 0U);
  EXPECT_TRUE(d.boundary_counter().clean());
  // a NaN at the float boundary: counted there, the drive sees 0
  s.i_phase_A[0] = std::nanf("");
  d.step(s, fc::DriveCommand<float>{20.0F / 6e4F, true}, o);
  EXPECT_EQ(d.boundary_counter().nan_input, 1U);
  s.i_phase_A[0] = 10.0F;
  // Vdc 0: the modulator's 1/vdc is a division by zero
  s.vdc_V = 0.0F;
  d.step(s, fc::DriveCommand<float>{20.0F / 6e4F, true}, o);
  EXPECT_GE(d.fixed().counters().modulator.div_by_zero, 1U);
  // a current beyond Q24 (+-128 A) saturates at the boundary
  s.vdc_V = 270.0F;
  s.i_phase_A[1] = 500.0F;
  d.step(s, fc::DriveCommand<float>{20.0F / 6e4F, true}, o);
  EXPECT_GE(d.boundary_counter().saturated, 1U);
  // a configuration beyond the formats counts in config
  fc::DriveConfig<float> big;
  big.limits.current_max_A = 400.0F;
  fx::FixedDrive fd;
  fd.configure(big);
  EXPECT_GE(fd.counters().config.saturated, 1U);
}

// The PASMC sliding-mode law's two sums as plain int64 adds (FixedPasmc::bind_motor's range
// proof, issue 10 fifth round) against the same law with every partial sum held and
// counted (Acc): equal results and equal counts at every edge of the law's int32 inputs and
// states (id, iq, w, em1, em2, dem2, v1, v2, s1, s2 at INT32_MIN/MAX, 0, +-1; eps, gam
// at 0 and their max) for the default gains and motor, plus 2e5 random cases (under UBSan
// too: a plain sum beyond int64 would be reported there, and would differ from the held one).
// Also: gains beyond the proof's bounds turn the plain form off (and there the held form
// does hold a partial sum at the edges: the plain one would have left int64).
TEST(FixedStages, PasmcPlainSumsEqualTheHeldSums) {
  const fc::DriveConfig<float> cf;
  fx::SatCounter cfg;
  const fx::FixedMotor mq = fx::make_fixed_motor(cf.motor, kTf, cfg);
  fx::FixedPasmc pq;
  pq.configure(fc::generated::kPreviewGainsDefault, cf.pasmc, kTf, 10, cfg);
  ASSERT_TRUE(cfg.clean());
  pq.bind_motor(mq);
  std::printf("PASMC plain sums: conditions 2^%.3f <= 2^32 - 1 (Q42), 2^%.3f <= 2^32 - 2 (Q33)\n",
              std::log2(static_cast<double>(pq.plain_load1())), std::log2(static_cast<double>(pq.plain_load2())));
  ASSERT_TRUE(pq.plain_sums());
  using In = fx::FixedPasmc::SlidingIn;
  const std::int32_t edges[] = {INT32_MIN, INT32_MIN + 1, -1, 0, 1, INT32_MAX - 1, INT32_MAX};
  long cases = 0, saturated = 0;
  const auto check = [&](const fx::FixedPasmc& p, const In& x) {
    fx::SatCounter c_plain, c_held;
    const auto a = p.sliding_law<fx::PlainSum<42>, fx::PlainSum<33>>(mq, x, c_plain);
    const auto b = p.sliding_law<fx::Acc<42>, fx::Acc<33>>(mq, x, c_held);
    ASSERT_EQ(a.q_phi1.raw(), b.q_phi1.raw()) << cases;
    ASSERT_EQ(a.q_n1.raw(), b.q_n1.raw()) << cases;
    ASSERT_EQ(a.q_phi2.raw(), b.q_phi2.raw()) << cases;
    ASSERT_EQ(a.q_n2.raw(), b.q_n2.raw()) << cases;
    ASSERT_EQ(c_plain.saturated, c_held.saturated) << cases;
    ++cases;
    saturated += c_held.saturated > 0U ? 1 : 0;
  };
  // the states s1, s2, eps, gam through a PASMC state: set by fast_step is too indirect;
  // FixedPasmc::set_sliding_state (test hook) sets them directly.
  const std::int32_t eps1_max = fx::from_double<12>(static_cast<double>(cf.pasmc.eps1_max), cfg).raw();
  const std::int32_t eps2_max = fx::from_double<1>(static_cast<double>(cf.pasmc.eps2_max), cfg).raw();
  const std::int32_t gam1_max = fx::from_double<34>(static_cast<double>(cf.pasmc.gam1_max), cfg).raw();
  const std::int32_t gam2_max = fx::from_double<34>(static_cast<double>(cf.pasmc.gam2_max), cfg).raw();
  std::mt19937 rng(0x5A5A);
  for (int n = 0; n < 7 * 7 * 7 * 7 * 7 * 7 * 7 * 2 * 2; ++n) {
    int r = n;
    const auto e = [&]() {
      const std::int32_t v = edges[r % 7];
      r /= 7;
      return v;
    };
    In x{};
    x.iq = fx::Amp::from_raw(e());
    x.omega = fx::Speed::from_raw(e());
    x.id = fx::Amp::from_raw(e());
    x.em1 = fx::Amp::from_raw(e());
    x.dem2 = fx::Accel::from_raw(e());
    x.em2 = fx::Speed::from_raw(e());
    const std::int32_t s = e();
    const bool at_max = (r & 1) != 0;
    const bool v_max = (r & 2) != 0;
    x.v1 = fx::ApS::from_raw(v_max ? INT32_MAX : INT32_MIN);
    x.v2 = fx::Jerk::from_raw(v_max ? INT32_MIN : INT32_MAX);
    fx::FixedPasmc p = pq;
    p.set_sliding_state(fx::Amp::from_raw(s), fx::Accel::from_raw(~s), fx::ApS::from_raw(at_max ? eps1_max : 0),
                        fx::Jerk::from_raw(at_max ? eps2_max : 0), fx::Fixed<34>::from_raw(at_max ? gam1_max : 0),
                        fx::Fixed<34>::from_raw(at_max ? gam2_max : 0));
    check(p, x);
  }
  for (int n = 0; n < 200000; ++n) {
    const auto v = [&]() { return static_cast<std::int32_t>(rng()) >> (rng() % 31); };
    In x{fx::Amp::from_raw(v()), fx::Amp::from_raw(v()),  fx::Speed::from_raw(v()), fx::Amp::from_raw(v()),
         fx::Speed::from_raw(v()), fx::Accel::from_raw(v()), fx::ApS::from_raw(v()),  fx::Jerk::from_raw(v())};
    fx::FixedPasmc p = pq;
    p.set_sliding_state(fx::Amp::from_raw(v()), fx::Accel::from_raw(v()),
                        fx::ApS::from_raw(static_cast<std::int32_t>(rng() % (static_cast<std::uint32_t>(eps1_max) + 1U))),
                        fx::Jerk::from_raw(static_cast<std::int32_t>(rng() % (static_cast<std::uint32_t>(eps2_max) + 1U))),
                        fx::Fixed<34>::from_raw(static_cast<std::int32_t>(rng() % (static_cast<std::uint32_t>(gam1_max) + 1U))),
                        fx::Fixed<34>::from_raw(static_cast<std::int32_t>(rng() % (static_cast<std::uint32_t>(gam2_max) + 1U))));
    check(p, x);
  }
  // s2 (Q41) likewise, every edge of dem2, em2, int2 and a stride through them
  long s2_cases = 0;
  for (const std::int32_t i2 : edges) {
    fx::FixedPasmc p = pq;
    p.set_int2(fx::Fixed<28>::from_raw(i2));
    for (std::int64_t a = INT32_MIN; a <= INT32_MAX; a += 65537 * 257) {
      for (const std::int32_t b : edges) {
        for (const std::int32_t da : {static_cast<std::int32_t>(a), b}) {
          fx::SatCounter c_plain, c_held;
          const fx::Accel x = p.surface2<fx::PlainSum<41>>(fx::Accel::from_raw(da), fx::Speed::from_raw(b), c_plain);
          const fx::Accel y = p.surface2<fx::Acc<41>>(fx::Accel::from_raw(da), fx::Speed::from_raw(b), c_held);
          ASSERT_EQ(x.raw(), y.raw()) << i2 << " " << da << " " << b;
          ASSERT_EQ(c_plain.saturated, c_held.saturated);
          ++s2_cases;
        }
      }
    }
  }
  // the acceleration bounds (Q44) and the model speed step (Q60) likewise: every edge
  // combination of their int32 inputs and a stride
  long other_cases = 0;
  std::vector<std::int32_t> grid(std::begin(edges), std::end(edges));
  for (std::int64_t a = INT32_MIN; a <= INT32_MAX; a += 33554467) grid.push_back(static_cast<std::int32_t>(a));
  for (const std::int32_t i : grid) {
    for (const std::int32_t w : grid) {
      for (const std::int32_t t : grid) {
        fx::SatCounter c_plain, c_held;
        const auto a = fx::FixedPasmc::accel_bounds_with<fx::PlainSum<44>>(mq, fx::Amp::from_raw(i), fx::Speed::from_raw(w),
                                                                          fx::Torque::from_raw(t), c_plain);
        const auto b = fx::FixedPasmc::accel_bounds(mq, fx::Amp::from_raw(i), fx::Speed::from_raw(w),
                                                    fx::Torque::from_raw(t), c_held);
        ASSERT_EQ(a.lo.raw(), b.lo.raw()) << i << " " << w << " " << t;
        ASSERT_EQ(a.hi.raw(), b.hi.raw()) << i << " " << w << " " << t;
        ASSERT_EQ(c_plain.saturated, c_held.saturated);
        ++other_cases;
      }
      fx::FixedPasmc p = pq;
      p.set_ym3(fx::Accel::from_raw(i));
      fx::SatCounter c_plain, c_held;
      ASSERT_EQ(p.model_speed_step<fx::PlainSum<60>>(fx::Jerk::from_raw(w), c_plain).raw(),
                p.model_speed_step<fx::Acc<60>>(fx::Jerk::from_raw(w), c_held).raw())
          << i << " " << w;
      ASSERT_EQ(c_plain.saturated, c_held.saturated);
      ++other_cases;
    }
  }
  std::printf("PASMC plain sums: %ld cases equal to the held sums, %ld of them saturated; s2: %ld cases; "
              "acceleration bounds, model speed step: %ld cases\n",
              cases, saturated, s2_cases, other_cases);
  std::printf("PASMC plain sums: conditions s2 2^%.3f, bounds 2^%.3f (<= 2^32 - 1), speed step 2^%.3f (<= 2^32 - 257), "
              "back EMF 2^%.3f (<= 2^31 - 1)\n",
              std::log2(static_cast<double>(pq.plain_load3())), std::log2(static_cast<double>(pq.plain_load4())),
              std::log2(static_cast<double>(pq.plain_load5())), std::log2(static_cast<double>(pq.plain_load6())));
  // the current window's back EMF (FixedUqModelError::window, plain_emf): two steps (the
  // second one primed, so the model error moves) at every edge of iq, id, w, weL
  long window_cases = 0;
  for (const std::int32_t i : grid) {
    for (const std::int32_t d : edges) {
      for (const std::int32_t w : edges) {
        for (const std::int32_t l : edges) {
          fx::FixedFastInputs in{};
          in.iq_A = fx::Amp::from_raw(i);
          in.id_A = fx::Amp::from_raw(d);
          in.mech.omega_rad_s = fx::Speed::from_raw(w);
          in.iq_limit_A = fx::from_double<24>(58.0, cfg);
          fx::FixedUqModelError e_plain, e_held;
          fx::SatCounter c_plain, c_held;
          for (int k = 0; k < 2; ++k) {
            const fx::FixedUqWindow a = e_plain.window(mq, in, fx::Ohm::from_raw(l), c_plain, true);
            const fx::FixedUqWindow b = e_held.window(mq, in, fx::Ohm::from_raw(l), c_held, false);
            ASSERT_EQ(a.lo_q50, b.lo_q50) << i << " " << d << " " << w << " " << l;
            ASSERT_EQ(a.hi_q50, b.hi_q50) << i << " " << d << " " << w << " " << l;
            ASSERT_EQ(e_plain.error_V().raw(), e_held.error_V().raw());
            e_plain.applied(fx::Volt::from_raw(l));
            e_held.applied(fx::Volt::from_raw(l));
            in.iq_A = fx::Amp::from_raw(~i);
          }
          ASSERT_EQ(c_plain.saturated, c_held.saturated);
          ++window_cases;
        }
      }
    }
  }
  std::printf("PASMC plain sums: current window's back EMF, %ld two-step cases equal\n", window_cases);
  EXPECT_GT(saturated, 0);  // the edges do reach the results' saturation (counted alike)

  // gains beyond the proof: k1 and k2 at 8000 /s (Q18 keeps them) with eps_max and gam_max
  // at their formats' ends: the bound fails, the plain form is off
  fc::PasmcGains<float> big = cf.pasmc;
  big.k1 = big.k2 = 8000.0F;
  big.eps1_max = 5.0e5F;
  big.gam1_max = big.gam2_max = 0.12F;
  big.eps2_max = 1.0e9F;
  fx::FixedPasmc pb;
  fx::SatCounter cfg_b;
  pb.configure(fc::generated::kPreviewGainsDefault, big, kTf, 10, cfg_b);
  pb.bind_motor(mq);
  std::printf("PASMC plain sums, large gains: conditions 2^%.3f, 2^%.3f\n",
              std::log2(static_cast<double>(pb.plain_load1())), std::log2(static_cast<double>(pb.plain_load2())));
  EXPECT_FALSE(pb.plain_sums());
  In x{fx::Amp::from_raw(INT32_MAX), fx::Amp::from_raw(INT32_MIN), fx::Speed::from_raw(INT32_MAX),
       fx::Amp::from_raw(INT32_MAX),  fx::Speed::from_raw(INT32_MAX), fx::Accel::from_raw(INT32_MAX),
       fx::ApS::zero(), fx::Jerk::zero()};
  pb.set_sliding_state(fx::Amp::from_raw(INT32_MAX), fx::Accel::from_raw(INT32_MAX),
                       fx::from_double<12>(5.0e5, cfg_b), fx::from_double<1>(1.0e9, cfg_b),
                       fx::from_double<34>(0.12, cfg_b), fx::from_double<34>(0.12, cfg_b));
  // the held form holds a partial sum there (counted): a plain sum would have left int64
  // (not run: that would be the undefined behaviour the proof excludes)
  fx::SatCounter c_held;
  (void)pb.sliding_law<fx::Acc<42>, fx::Acc<33>>(mq, x, c_held);
  EXPECT_GT(c_held.saturated, 0U);
}

// The drive's own sums as plain int64 adds (FixedDrive::bind_plain_sums' range proof and
// FixedSpeedObserver::configure's, issue 10 sixth round) against the same sums held and
// counted (Acc): equal results and equal counts at every edge combination of their int32
// inputs (INT32_MIN/MAX, 0, +-1 and a stride) and at random inputs, for the default drive
// (under ASan+UBSan too: a plain sum beyond int64 would be reported there). A drive whose
// constants fail the proof (5 ms period, small L, large psi) runs them held, and there the
// held form does hold a partial sum at the edges: a plain one would have left int64.
namespace {
std::vector<std::int32_t> edge_grid() {
  std::vector<std::int32_t> g = {INT32_MIN, INT32_MIN + 1, -1, 0, 1, INT32_MAX - 1, INT32_MAX};
  for (std::int64_t a = INT32_MIN; a <= INT32_MAX; a += 159072863) g.push_back(static_cast<std::int32_t>(a));
  return g;
}

struct PlainHeldCompare {
  long cases = 0, saturated = 0;
  // plain and held results (raw) and counts equal; returns false at the first difference
  template <typename F>
  void operator()(F&& pair) {
    fx::SatCounter c_plain, c_held;
    const auto r = pair(c_plain, c_held);
    ASSERT_EQ(r.first, r.second) << "case " << cases;
    ASSERT_EQ(c_plain.saturated, c_held.saturated) << "case " << cases;
    ++cases;
    saturated += c_held.saturated > 0U ? 1 : 0;
  }
};

// every plain sum of d whose proof holds against its held twin; the number of held sums
// that held a partial sum (counted) for the ones whose proof fails
long check_drive_sums(const fx::FixedDrive& drive, PlainHeldCompare& cmp, const std::vector<std::int32_t>& grid) {
  using Dq = fx::FixedDrive::Dq;
  const fx::FixedDrive::PlainSums& ps = drive.plain_sums();
  long held_overflows = 0;
  const auto held_count = [&](fx::SatCounter& c) { held_overflows += c.saturated > 0U ? 1 : 0; };
  for (const std::int32_t a : grid) {
    for (const std::int32_t b : grid) {
      const fx::Amp iq = fx::Amp::from_raw(a);
      const fx::Speed w = fx::Speed::from_raw(b);
      if (ps.known_accel) {
        cmp([&](fx::SatCounter& cp, fx::SatCounter& ch) {
          return std::make_pair(fx::FixedDrive::known_accel_with<fx::PlainSum<44>>(drive.motor(), iq, w, cp).raw(),
                                fx::FixedDrive::known_accel_with<fx::Acc<44>>(drive.motor(), iq, w, ch).raw());
        });
      }
      const fx::Accel a0 = fx::Accel::from_raw(a), a1 = fx::Accel::from_raw(b);
      if (ps.speed_step) {
        cmp([&](fx::SatCounter& cp, fx::SatCounter& ch) {
          return std::make_pair(drive.speed_step_with<fx::PlainSum<61>>(a0, a1, cp).raw(),
                                drive.speed_step_with<fx::Acc<61>>(a0, a1, ch).raw());
        });
      } else {
        fx::SatCounter ch;
        (void)drive.speed_step_with<fx::Acc<61>>(a0, a1, ch);
        held_count(ch);
      }
      fx::FixedSpeedObserver ob = drive.observer();
      ob.set_omega(w);
      if (ob.plain_advance()) {
        cmp([&](fx::SatCounter& cp, fx::SatCounter& ch) {
          return std::make_pair(ob.advance_with<fx::PlainSum<67>>(a0, cp).raw(), ob.advance_with<fx::Acc<67>>(a0, ch).raw());
        });
      } else {
        fx::SatCounter ch;
        (void)ob.advance_with<fx::Acc<67>>(a0, ch);
        held_count(ch);
      }
    }
  }
  // the delay prediction: five int32 inputs, every edge combination (7^5) and the stride in each
  std::vector<std::int32_t> e(grid.begin(), grid.begin() + 7);
  const auto delay_case = [&](std::int32_t id, std::int32_t iq, std::int32_t ud, std::int32_t uq, std::int32_t w) {
    const Dq i{fx::Amp::from_raw(id), fx::Amp::from_raw(iq)};
    const fx::Volt vd = fx::Volt::from_raw(ud), vq = fx::Volt::from_raw(uq);
    const fx::Speed om = fx::Speed::from_raw(w);
    if (ps.delay) {
      cmp([&](fx::SatCounter& cp, fx::SatCounter& ch) {
        const Dq x = drive.predicted_currents_with<fx::PlainSum<54>>(i, vd, vq, om, cp);
        const Dq y = drive.predicted_currents_with<fx::Acc<54>>(i, vd, vq, om, ch);
        EXPECT_EQ(x.d.raw(), y.d.raw());
        return std::make_pair(x.q.raw(), y.q.raw());
      });
    } else {
      fx::SatCounter ch;
      (void)drive.predicted_currents_with<fx::Acc<54>>(i, vd, vq, om, ch);
      held_count(ch);
    }
  };
  for (const std::int32_t id : e)
    for (const std::int32_t iq : e)
      for (const std::int32_t ud : e)
        for (const std::int32_t uq : e)
          for (const std::int32_t w : e) delay_case(id, iq, ud, uq, w);
  for (const std::int32_t s : grid) {
    delay_case(s, INT32_MAX, INT32_MAX, INT32_MIN, s);
    delay_case(INT32_MIN, s, INT32_MIN, s, INT32_MAX);
    delay_case(s, s, s, s, s);
  }
  std::mt19937 rng(0x0B5);
  const auto v = [&]() { return static_cast<std::int32_t>(rng()) >> (rng() % 31); };
  for (int n = 0; n < 100000; ++n) {
    delay_case(v(), v(), v(), v(), v());
    const fx::Amp iq = fx::Amp::from_raw(v());
    const fx::Speed w = fx::Speed::from_raw(v());
    const fx::Accel a0 = fx::Accel::from_raw(v()), a1 = fx::Accel::from_raw(v());
    if (ps.known_accel) {
      cmp([&](fx::SatCounter& cp, fx::SatCounter& ch) {
        return std::make_pair(fx::FixedDrive::known_accel_with<fx::PlainSum<44>>(drive.motor(), iq, w, cp).raw(),
                              fx::FixedDrive::known_accel_with<fx::Acc<44>>(drive.motor(), iq, w, ch).raw());
      });
    }
    if (ps.speed_step) {
      cmp([&](fx::SatCounter& cp, fx::SatCounter& ch) {
        return std::make_pair(drive.speed_step_with<fx::PlainSum<61>>(a0, a1, cp).raw(),
                              drive.speed_step_with<fx::Acc<61>>(a0, a1, ch).raw());
      });
    }
  }
  return held_overflows;
}
}  // namespace

TEST(FixedStages, DrivePlainSumsEqualTheHeldSums) {
  const std::vector<std::int32_t> grid = edge_grid();
  const fc::DriveConfig<float> cf;
  fx::FixedDrive dflt;
  dflt.configure(cf);
  ASSERT_TRUE(dflt.counters().config.clean());
  const fx::FixedDrive::PlainSums& ps = dflt.plain_sums();
  std::printf("drive plain sums: known acceleration 2^%.3f (<= 2^32 - 1), delay 2^%.3f (<= 2^32 - 1), "
              "speed step 2^%.3f (<= 2^32 - 2^10), observer advance 2^%.3f (<= 2^32 - 16)\n",
              std::log2(static_cast<double>(ps.load_known_accel)), std::log2(static_cast<double>(ps.load_delay)),
              std::log2(static_cast<double>(ps.load_speed_step)),
              std::log2(static_cast<double>(dflt.observer().plain_load())));
  ASSERT_TRUE(ps.known_accel && ps.delay && ps.speed_step && dflt.observer().plain_advance());
  PlainHeldCompare cmp;
  EXPECT_EQ(check_drive_sums(dflt, cmp, grid), 0);
  std::printf("drive plain sums: %ld cases equal to the held sums, %ld of them saturated\n", cmp.cases, cmp.saturated);
  EXPECT_GT(cmp.saturated, 0);  // the edges do reach the results' saturation (counted alike)

  // constants beyond the proof: the sums run held, and the held form holds at the edges
  fc::DriveConfig<float> big = cf;
  big.pwm_period_s = 5e-3F;
  big.motor.L_H = 0.2e-3F;
  big.motor.psi_Wb = 0.1F;
  fx::FixedDrive fb;
  fb.configure(big);
  const fx::FixedDrive::PlainSums& pb = fb.plain_sums();
  std::printf("drive plain sums, 5 ms period: loads 2^%.3f, 2^%.3f, 2^%.3f, 2^%.3f\n",
              std::log2(static_cast<double>(pb.load_known_accel)), std::log2(static_cast<double>(pb.load_delay)),
              std::log2(static_cast<double>(pb.load_speed_step)), std::log2(static_cast<double>(fb.observer().plain_load())));
  EXPECT_FALSE(pb.delay);
  EXPECT_FALSE(pb.speed_step);
  EXPECT_FALSE(fb.observer().plain_advance());
  PlainHeldCompare cmp_b;
  const long held = check_drive_sums(fb, cmp_b, grid);
  std::printf("drive plain sums, 5 ms period: %ld held cases held a partial sum; %ld plain cases equal\n", held, cmp_b.cases);
  EXPECT_GT(held, 0);
}

// The whole step with the plain sums and the folded gains against the same drive with every
// sum held and every gain unfolded (force_checked_forms): the same duties, telemetry and counters step by step, for each
// controller, from random and extreme sensor inputs (int32 ends of the phase currents,
// the bus voltage and the flowmeter included), so the step's plain branch is wired as its
// held one.
TEST(FixedStages, DriveStepWithPlainSumsEqualsTheHeldStep) {
  const fc::ControllerKind kinds[] = {fc::ControllerKind::kPi, fc::ControllerKind::kSmc, fc::ControllerKind::kPasmc};
  const std::int32_t edges[] = {INT32_MIN, INT32_MIN + 1, -1, 0, 1, INT32_MAX - 1, INT32_MAX};
  long steps = 0, events = 0;
  for (const fc::ControllerKind kind : kinds) {
    fc::DriveConfig<float> cf;
    cf.controller = kind;
    fx::FixedDrive a, b;
    a.configure(cf);
    b.configure(cf);
    b.force_checked_forms();
    ASSERT_TRUE(a.plain_sums().delay && a.observer().plain_advance() && a.gains_folded());
    ASSERT_FALSE(b.plain_sums().delay || b.observer().plain_advance() || b.observer().gains_folded());
    std::mt19937 rng(static_cast<unsigned>(kind) + 7U);
    fx::SatCounter cq;
    fx::FixedSensorInputs s{};
    for (int k = 0; k < 6; ++k) s.i_phase_A[k] = fx::Amp::zero();
    s.theta_m = fx::Angle{0};
    s.vdc_V = fx::from_double<20>(270.0, cq);
    s.flowmeter_m3_s = fx::from_double<40>(0.5e-3, cq);
    a.reset_steady(fx::from_double<40>(0.5e-3, cq), s);
    b.reset_steady(fx::from_double<40>(0.5e-3, cq), s);
    for (int n = 0; n < 6000; ++n) {
      const bool wild = (n / 500) % 2 == 1;  // blocks of nominal-ish and of extreme inputs
      for (int k = 0; k < 6; ++k) {
        const std::int32_t r = wild ? edges[rng() % 7] : static_cast<std::int32_t>(rng()) >> (4 + rng() % 27);
        s.i_phase_A[k] = fx::Amp::from_raw(r);
      }
      s.theta_m = fx::Angle{static_cast<std::uint32_t>(rng())};
      s.vdc_V = fx::Volt::from_raw(wild ? edges[rng() % 7] : static_cast<std::int32_t>(270 << 20) + static_cast<std::int32_t>(rng() % 4096));
      s.flowmeter_m3_s = fx::Flow::from_raw(wild ? edges[rng() % 7] : static_cast<std::int32_t>(rng() >> 8));
      const fx::FixedDriveCommand cmd{fx::Flow::from_raw(static_cast<std::int32_t>(rng() >> 9)), (rng() % 8) != 0};
      fx::FixedDriveOutput oa{}, ob{};
      a.step(s, cmd, oa);
      b.step(s, cmd, ob);
      for (int k = 0; k < 6; ++k) ASSERT_EQ(oa.duty[k].raw(), ob.duty[k].raw()) << n << " " << k;
      ASSERT_EQ(oa.enable, ob.enable);
      const fx::FixedDriveTelemetry& ta = a.telemetry();
      const fx::FixedDriveTelemetry& tb = b.telemetry();
      ASSERT_EQ(ta.id_A.raw(), tb.id_A.raw()) << n;
      ASSERT_EQ(ta.iq_A.raw(), tb.iq_A.raw()) << n;
      ASSERT_EQ(ta.omega_rad_s.raw(), tb.omega_rad_s.raw()) << n;
      ASSERT_EQ(ta.accel_rad_s2.raw(), tb.accel_rad_s2.raw()) << n;
      ASSERT_EQ(ta.load_torque_Nm.raw(), tb.load_torque_Nm.raw()) << n;
      ASSERT_EQ(ta.ud_V.raw(), tb.ud_V.raw()) << n;
      ASSERT_EQ(ta.uq_V.raw(), tb.uq_V.raw()) << n;
      ASSERT_EQ(ta.ux_V.raw(), tb.ux_V.raw()) << n;
      ASSERT_EQ(ta.uy_V.raw(), tb.uy_V.raw()) << n;
      ASSERT_EQ(ta.u_demand_V.raw(), tb.u_demand_V.raw()) << n;
      ASSERT_EQ(ta.u_limit_V.raw(), tb.u_limit_V.raw()) << n;
      ASSERT_EQ(ta.voltage_limited, tb.voltage_limited) << n;
      ASSERT_EQ(ta.duty_clamped, tb.duty_clamped) << n;
      const fx::FixedDriveCounters& na = a.counters();
      const fx::FixedDriveCounters& nb = b.counters();
      ASSERT_EQ(na.measure.saturated, nb.measure.saturated) << n;
      ASSERT_EQ(na.observer.saturated, nb.observer.saturated) << n;
      ASSERT_EQ(na.delay.saturated, nb.delay.saturated) << n;
      ASSERT_EQ(na.total(), nb.total()) << n;
      ++steps;
    }
    events += static_cast<long>(a.counters().total());
  }
  std::printf("drive step, plain against held sums: %ld steps equal, %ld arithmetic events counted alike\n", steps, events);
  EXPECT_GT(events, 0);  // the extreme blocks do reach saturations
}

// FoldedGain (k 2^S in Q(Fk + S) where it fits, its products rounded by 32 bits) against
// mul<Fr>(k, e) rounded by 32 - S bits: the same integers and counts for every k and e at
// the int32 edges, a stride and random values (k 2^S beyond int32 included: there the
// unfolded product itself), for each of the four uses; the default drive folds all four.
namespace {
template <int Fk, int S, int Fr, int Fe>
void check_folded(long& cases, long& folded, long& saturated) {
  const std::vector<std::int32_t> grid = edge_grid();
  std::mt19937 rng(0xF01D + Fk);
  const auto v = [&]() { return static_cast<std::int32_t>(rng()) >> (rng() % 31); };
  std::vector<std::int32_t> ks = grid;
  for (int n = 0; n < 200; ++n) ks.push_back(v());
  for (const std::int32_t kr : ks) {
    fx::FoldedGain<Fk, S> g;
    g.set(fx::Fixed<Fk>::from_raw(kr));
    ASSERT_EQ(g.value().raw(), kr);
    folded += g.folded() ? 1 : 0;
    std::vector<std::int32_t> es = grid;
    for (int n = 0; n < 300; ++n) es.push_back(v());
    for (const std::int32_t er : es) {
      fx::SatCounter c_fold, c_mul;
      const fx::Fixed<Fe> e = fx::Fixed<Fe>::from_raw(er);
      const fx::Fixed<Fr> a = g.template mul_by<Fr>(e, c_fold);
      const fx::Fixed<Fr> b = fx::mul<Fr>(fx::Fixed<Fk>::from_raw(kr), e, c_mul);
      ASSERT_EQ(a.raw(), b.raw()) << kr << " " << er;
      ASSERT_EQ(c_fold.saturated, c_mul.saturated) << kr << " " << er;
      saturated += c_mul.saturated > 0U ? 1 : 0;
      ++cases;
    }
  }
}
}  // namespace

TEST(FixedStages, FoldedGainsEqualTheirProducts) {
  long cases = 0, folded = 0, saturated = 0;
  check_folded<31, 1, 32, 32>(cases, folded, saturated);  // observer l_theta err
  check_folded<19, 1, 20, 32>(cases, folded, saturated);  // observer l_omega err
  check_folded<24, 4, 20, 24>(cases, folded, saturated);  // x-y kp i
  check_folded<40, 2, 30, 20>(cases, folded, saturated);  // tf p omega
  std::printf("folded gains: %ld cases equal to mul, %ld of the gains folded, %ld products saturated (unfolded ones)\n",
              cases, folded, saturated);
  EXPECT_GT(folded, 0);
  EXPECT_GT(saturated, 0);
  fx::FixedDrive d;
  d.configure(fc::DriveConfig<float>{});
  EXPECT_TRUE(d.gains_folded());
}
