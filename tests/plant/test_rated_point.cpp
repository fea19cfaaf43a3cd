// Rated point (Table 1 / Table 2: 56 L/min, 6000 rpm, 8.0 MPa) and mesh ripple.
//
// Tolerances: the targets are the paper's / NOTES' rounded figures (2-3 digits).
// The closed forms give 5997 rpm, 8.0005 MPa, 6.203 L/min, 62.20 L/min, 13.733 N m.
// The dynamic run adds the averaging error of a window that is not a whole number
// of mesh periods (< 1/140 of the ripple, about 0.1 %) and the covariance of the
// outlet-pressure ripple with the orifice square root (about 0.1 %).
// Hence 1 % on speed, theoretical flow and torque, 2 % on pressure and leakage.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <vector>

#include "fuelpump/plant/plant.hpp"

namespace fp = fuelpump::plant;

namespace {
constexpr double kRatedFlow_m3_s = fp::paper::kRatedFlow_m3_s;
constexpr double kRatedSpeed_rpm = fp::paper::kRatedSpeed_rpm;
constexpr double kRatedPo_Pa = fp::paper::kRatedOutletPressure_Pa;
constexpr double kLeakageTarget_lpm = 6.2;        // NOTES, Eq.(8) at 7.7 MPa
constexpr double kTheoreticalTarget_lpm = 62.2;   // NOTES, Eq.(7) at 6000 rpm
constexpr double kTorqueTarget_Nm = 13.7;         // brief / NOTES independent model
constexpr int kSettleSteps = 4000;                // 0.2 s
constexpr int kAverageSteps = 2000;               // 0.1 s = about 140 mesh periods

// Steady-state d-q voltages of Eq.(1) for id = 0 at constant speed.
fp::DqVoltageCommand steady_voltage(const fp::PlantParams& p, double iq_A, double omega_m) {
  const double we = p.motor.pole_pairs * omega_m;
  return fp::DqVoltageCommand{-we * p.motor.L_H * iq_A, p.motor.R_ohm * iq_A + we * p.motor.psi_Wb, 0.0, 0.0};
}

struct Means {
  double omega_rad_s = 0, Po_Pa = 0, Ql = 0, Qt = 0, Qout = 0, TL = 0;
};

Means run_rated(const fp::PlantParams& p) {
  fp::Plant plant(p);
  plant.reset_steady(kRatedFlow_m3_s);
  const fp::DqVoltageCommand u = steady_voltage(p, plant.state().iq_A, plant.state().omega_m_rad_s);
  for (int n = 0; n < kSettleSteps; ++n) plant.step_dq_voltage(u);
  Means m;
  for (int n = 0; n < kAverageSteps; ++n) {
    plant.step_dq_voltage(u);
    const fp::PlantOutputs o = plant.outputs();
    m.omega_rad_s += plant.state().omega_m_rad_s;
    m.Po_Pa += o.Po_Pa;
    m.Ql += o.Ql_m3_s;
    m.Qt += o.Qt_m3_s;
    m.Qout += o.Qout_m3_s;
    m.TL += o.TL_Nm;
  }
  for (double* v : {&m.omega_rad_s, &m.Po_Pa, &m.Ql, &m.Qt, &m.Qout, &m.TL}) *v /= kAverageSteps;
  return m;
}

class RatedPoint : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    fp::Plant plant;
    plant.reset_steady(kRatedFlow_m3_s);
    reset_ = plant.state();
    reset_TL_Nm_ = plant.pump().mean_load_torque_Nm(reset_.Po_Pa);
    means_ = run_rated(fp::PlantParams{});
    const fp::DqVoltageCommand u = steady_voltage(plant.params(), reset_.iq_A, reset_.omega_m_rad_s);
    std::printf("[rated] reset_steady(56 L/min): %.2f rpm, Po %.4f MPa, iq %.3f A, mean TL %.4f N m, "
                "ud %.2f V, uq %.2f V, |u| %.2f V (Vdc/sqrt3 = %.2f V)\n",
                reset_.omega_m_rad_s / fp::kRadSPerRpm, reset_.Po_Pa / 1e6, reset_.iq_A, reset_TL_Nm_, u.ud_V, u.uq_V,
                std::hypot(u.ud_V, u.uq_V), fp::paper::kDcBus_V / fp::kSqrt3);
    std::printf("[rated] 0.1 s mean after 0.2 s: %.2f rpm, Po %.4f MPa, Qt %.3f L/min, Ql %.3f L/min, "
                "Qout %.3f L/min, TL %.4f N m\n",
                means_.omega_rad_s / fp::kRadSPerRpm, means_.Po_Pa / 1e6, means_.Qt / fp::kM3sPerLpm,
                means_.Ql / fp::kM3sPerLpm, means_.Qout / fp::kM3sPerLpm, means_.TL);
  }
  static fp::PlantState reset_;
  static double reset_TL_Nm_;
  static Means means_;
};
fp::PlantState RatedPoint::reset_{};
double RatedPoint::reset_TL_Nm_ = 0.0;
Means RatedPoint::means_{};
}  // namespace

TEST_F(RatedPoint, ResetSpeedWithinOnePercentOf6000rpm) {
  EXPECT_NEAR(reset_.omega_m_rad_s / fp::kRadSPerRpm / kRatedSpeed_rpm, 1.0, 0.01);
}

TEST_F(RatedPoint, RunningSpeedWithinOnePercentOf6000rpm) {
  EXPECT_NEAR(means_.omega_rad_s / fp::kRadSPerRpm / kRatedSpeed_rpm, 1.0, 0.01);
}

TEST_F(RatedPoint, MeanOutletPressureWithinTwoPercentOf8MPa) {
  EXPECT_NEAR(reset_.Po_Pa / kRatedPo_Pa, 1.0, 0.02);
  EXPECT_NEAR(means_.Po_Pa / kRatedPo_Pa, 1.0, 0.02);
}

TEST_F(RatedPoint, LeakageAbout6_2Lpm) {
  EXPECT_NEAR(means_.Ql / fp::kM3sPerLpm / kLeakageTarget_lpm, 1.0, 0.02);
}

TEST_F(RatedPoint, TheoreticalFlowAbout62_2Lpm) {
  EXPECT_NEAR(means_.Qt / fp::kM3sPerLpm / kTheoreticalTarget_lpm, 1.0, 0.01);
}

TEST_F(RatedPoint, DeliveredFlowIs56Lpm) {
  EXPECT_NEAR(means_.Qout / kRatedFlow_m3_s, 1.0, 0.005);
}

TEST_F(RatedPoint, MeanLoadTorqueAbout13_7Nm) {
  EXPECT_NEAR(reset_TL_Nm_ / kTorqueTarget_Nm, 1.0, 0.01);
  EXPECT_NEAR(means_.TL / kTorqueTarget_Nm, 1.0, 0.01);
}

TEST(RatedPointAlgebraicOutlet, SameMeansAsOutletVolume) {
  fp::PlantParams p;
  p.hydraulics.V_outlet_m3 = 0.0;  // paper's algebraic outlet
  const Means m = run_rated(p);
  std::printf("[rated, V_outlet = 0] %.2f rpm, Po %.4f MPa, Qout %.3f L/min, TL %.4f N m\n",
              m.omega_rad_s / fp::kRadSPerRpm, m.Po_Pa / 1e6, m.Qout / fp::kM3sPerLpm, m.TL);
  EXPECT_NEAR(m.omega_rad_s / fp::kRadSPerRpm / kRatedSpeed_rpm, 1.0, 0.01);
  EXPECT_NEAR(m.Po_Pa / kRatedPo_Pa, 1.0, 0.02);
  EXPECT_NEAR(m.TL / kTorqueTarget_Nm, 1.0, 0.01);
}

// ---------------------------------------------------------------- ripple
namespace {
constexpr double kRippleSpeed_rev_s = 100.0;   // 6000 rpm exactly: 200 PWM periods per turn
constexpr int kRippleRevs = 10;
constexpr double kHugeInertia_kg_m2 = 1e3;     // constant speed
constexpr int kTeeth = fp::paper::kTeeth;

struct RippleRecord {
  std::vector<double> TL, Qt;
};

RippleRecord record_constant_speed() {
  fp::PlantParams p;
  p.motor.J_kg_m2 = kHugeInertia_kg_m2;
  fp::Plant plant(p);
  plant.reset_steady(kRatedFlow_m3_s);
  fp::PlantState s = plant.state();
  s.omega_m_rad_s = kRippleSpeed_rev_s * fp::kTwoPi;
  plant.reset(s);
  const fp::DqVoltageCommand u = steady_voltage(p, s.iq_A, s.omega_m_rad_s);
  const int steps_per_rev = static_cast<int>(std::lround(p.inverter.f_pwm_Hz / kRippleSpeed_rev_s));
  for (int n = 0; n < steps_per_rev; ++n) plant.step_dq_voltage(u);  // one turn to settle Po
  RippleRecord r;
  for (int n = 0; n < kRippleRevs * steps_per_rev; ++n) {
    plant.step_dq_voltage(u);
    const fp::PlantOutputs o = plant.outputs();
    r.TL.push_back(o.TL_Nm);
    r.Qt.push_back(o.Qt_m3_s);
  }
  return r;
}

double mean_of(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}
}  // namespace

TEST(MeshRipple, LoadTorqueSpectrumPeaksAtZTimesShaftFrequency) {
  const RippleRecord r = record_constant_speed();
  const std::size_t N = r.TL.size();
  const double m = mean_of(r.TL);
  // DFT bin k = k / kRippleRevs shaft orders; expect the peak at z shaft orders.
  std::size_t best = 0;
  double best_mag = 0.0;
  for (std::size_t k = 1; k < N / 2; ++k) {
    std::complex<double> acc(0.0, 0.0);
    for (std::size_t n = 0; n < N; ++n) {
      const double a = -fp::kTwoPi * static_cast<double>(k * n % N) / static_cast<double>(N);
      acc += (r.TL[n] - m) * std::complex<double>(std::cos(a), std::sin(a));
    }
    if (std::abs(acc) > best_mag) {
      best_mag = std::abs(acc);
      best = k;
    }
  }
  double lo = r.TL[0], hi = r.TL[0];
  for (double x : r.TL) {
    lo = std::min(lo, x);
    hi = std::max(hi, x);
  }
  std::printf("[ripple] TL mean %.3f N m, peak-to-peak %.3f N m (%.1f %%), spectral peak at order %.1f\n", m, hi - lo,
              100.0 * (hi - lo) / m, static_cast<double>(best) / kRippleRevs);
  EXPECT_EQ(best, static_cast<std::size_t>(kTeeth * kRippleRevs));
}

TEST(MeshRipple, TheoreticalFlowCrossesItsMeanTwicePerTooth) {
  const RippleRecord r = record_constant_speed();
  const double m = mean_of(r.Qt);
  int crossings = 0;
  for (std::size_t n = 1; n < r.Qt.size(); ++n) {
    if ((r.Qt[n - 1] - m) * (r.Qt[n] - m) < 0.0) ++crossings;
  }
  EXPECT_EQ(crossings, 2 * kTeeth * kRippleRevs);
}
