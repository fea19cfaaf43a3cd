// Gear pump and hydraulics, Eq.(6)-(13) (pump.hpp), algebraic pieces.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "fuelpump/plant/pump.hpp"

namespace fp = fuelpump::plant;

namespace {
constexpr double kMm = 1e-3;
constexpr double kDeg = fp::kPi / 180.0;
constexpr int kSamplesPerPitch = 20000;
constexpr double kRatedOmega_rad_s = fp::paper::kRatedSpeed_rpm * fp::kRadSPerRpm;

const fp::PlantParams kParams{};
}  // namespace

TEST(PumpGeometry, MatchesNotes) {
  const fp::PumpGeometry g = fp::pump_geometry(kParams.pump);
  EXPECT_NEAR(g.Rc_m, 18.0 * kMm, 1e-12);
  EXPECT_NEAR(g.Ra_m, 20.5 * kMm, 1e-12);
  EXPECT_NEAR(g.Rb_m, 16.44 * kMm, 0.005 * kMm);     // 17.5 mm cos 20 deg = 16.445 mm
  EXPECT_NEAR(g.Pb_m, 7.380 * kMm, 0.0005 * kMm);    // pi 2.5 mm cos 20 deg
  EXPECT_NEAR(g.Pb_m, fp::kTwoPi * g.Rb_m / 14.0, 1e-15);
  EXPECT_NEAR(g.alpha_w_rad, 24.0 * kDeg, 0.05 * kDeg);
  // Eq.(7): 10.37 cm3 per revolution.
  EXPECT_NEAR(g.displacement_m3_rad * fp::kTwoPi, 10.37e-6, 0.005e-6);
}

TEST(PumpMesh, PositionSpansOneBasePitchPerTooth) {
  const fp::PumpModel pump(kParams);
  const fp::PumpGeometry& g = pump.geometry();
  EXPECT_EQ(pump.mesh_position_m(0.0), 0.0);
  for (int n = 0; n < kSamplesPerPitch; ++n) {
    const double th = g.pitch_angle_rad * (n - kSamplesPerPitch / 2) / kSamplesPerPitch;
    const double x = pump.mesh_position_m(th);
    ASSERT_GE(x, -0.5 * g.Pb_m - 1e-15);
    ASSERT_LT(x, 0.5 * g.Pb_m);
    EXPECT_NEAR(pump.mesh_position_m(th + g.pitch_angle_rad), x, 1e-15);  // z periods per revolution
  }
}

TEST(PumpFlow, Eq6MeanOverPitchIsEq7) {
  const fp::PumpModel pump(kParams);
  const fp::PumpGeometry& g = pump.geometry();
  double sum = 0.0;
  for (int n = 0; n < kSamplesPerPitch; ++n) {
    const double th = g.pitch_angle_rad * (n + 0.5) / kSamplesPerPitch;  // midpoint rule
    sum += pump.theoretical_flow_m3_s(pump.mesh_position_m(th), kRatedOmega_rad_s);
  }
  const double mean = sum / kSamplesPerPitch;
  EXPECT_NEAR(mean / pump.mean_theoretical_flow_m3_s(kRatedOmega_rad_s), 1.0, 1e-8);
}

TEST(PumpTorque, MeanOverPitchMatchesClosedForm) {
  const fp::PumpModel pump(kParams);
  const fp::PumpGeometry& g = pump.geometry();
  const double Po = fp::paper::kRatedOutletPressure_Pa;
  double sum = 0.0;
  for (int n = 0; n < kSamplesPerPitch; ++n) {
    const double th = g.pitch_angle_rad * (n + 0.5) / kSamplesPerPitch;
    sum += pump.load_torque_Nm(pump.mesh_position_m(th), Po);
  }
  EXPECT_NEAR(sum / kSamplesPerPitch / pump.mean_load_torque_Nm(Po), 1.0, 1e-8);
}

TEST(PumpTorque, LosslessGearsGiveHydraulicPowerOverSpeed) {
  // eta1 = eta2 = 1: TL omega = (Po - Pi) Qt at every mesh position.
  fp::PlantParams p;
  p.pump.eta1 = 1.0;
  p.pump.eta2 = 1.0;
  const fp::PumpModel pump(p);
  const double Po = 5e6;
  for (double x = -3.6e-3; x <= 3.6e-3; x += 0.3e-3) {
    const double lhs = pump.load_torque_Nm(x, Po) * kRatedOmega_rad_s;
    const double rhs = (Po - p.hydraulics.Pi_Pa) * pump.theoretical_flow_m3_s(x, kRatedOmega_rad_s);
    EXPECT_NEAR(lhs / rhs, 1.0, 1e-12) << x;
  }
}

TEST(Orifice, PaperLawAboveTransition) {
  const double K = 1e-7;
  const double tr = fp::assumed::kOrificeTransition_Pa;
  for (double dp : {tr, 2.0 * tr, 1e6, 8e6}) {
    EXPECT_DOUBLE_EQ(fp::orifice_flow_m3_s(K, dp, tr), K * std::sqrt(dp));
    EXPECT_DOUBLE_EQ(fp::orifice_flow_m3_s(K, -dp, tr), -K * std::sqrt(dp));
  }
}

TEST(Orifice, RegularisedPartIsContinuousWithSlopeAndMonotonic) {
  const double K = 1e-7;
  const double tr = fp::assumed::kOrificeTransition_Pa;
  const double eps = 1e-6 * tr;
  // Value continuous at the transition (laminar branch just below meets K sqrt(tr)).
  const double just_below = tr * (1.0 - 1e-12);
  EXPECT_NEAR(fp::orifice_flow_m3_s(K, just_below, tr) / (K * std::sqrt(tr)), 1.0, 1e-9);
  // Slope continuous: one-sided difference quotients agree.
  const double slope_in = (fp::orifice_flow_m3_s(K, tr, tr) - fp::orifice_flow_m3_s(K, tr - eps, tr)) / eps;
  const double slope_out = (fp::orifice_flow_m3_s(K, tr + eps, tr) - fp::orifice_flow_m3_s(K, tr, tr)) / eps;
  EXPECT_NEAR(slope_in / slope_out, 1.0, 1e-4);
  // Odd, strictly increasing through zero, finite slope at zero.
  double prev = fp::orifice_flow_m3_s(K, -2.0 * tr, tr);
  for (int n = -1999; n <= 2000; ++n) {
    const double dp = tr * n / 1000.0;
    const double q = fp::orifice_flow_m3_s(K, dp, tr);
    ASSERT_GT(q, prev) << dp;
    EXPECT_DOUBLE_EQ(fp::orifice_flow_m3_s(K, -dp, tr), -q);
    prev = q;
  }
  EXPECT_NEAR(fp::orifice_flow_m3_s(K, eps, tr) / eps, 1.25 * K / std::sqrt(tr), 1e-6 * K / std::sqrt(tr));
}

TEST(Orifice, InverseRoundTrip) {
  const double K = 1e-7;
  const double tr = fp::assumed::kOrificeTransition_Pa;
  for (double dp : {-8e6, -3e4, -1.5e4, -10.0, 0.0, 1e-3, 7e3, 1.99e4, 2e4, 1e5, 8e6}) {
    const double q = fp::orifice_flow_m3_s(K, dp, tr);
    EXPECT_NEAR(fp::orifice_dp_for_flow_Pa(K, q, tr), dp, 1e-9 * std::max(1.0, std::fabs(dp))) << dp;
  }
}

// NOTES: 20 L/min ~ 2120 rpm (1.1 MPa), 35 L/min ~ 3740 rpm (3.2 MPa), 56 L/min ~ 6000 rpm (8.0 MPa).
// The notes round to 3 significant digits; 1 % on speed, 2 % on pressure.
TEST(FlowToSpeed, Eq11And12MatchNotes) {
  struct Row { double flow_lpm, speed_rpm, Po_MPa; };
  for (const Row r : {Row{20.0, 2120.0, 1.1}, Row{35.0, 3740.0, 3.2}, Row{56.0, 6000.0, 8.0}}) {
    const double q = r.flow_lpm * fp::kM3sPerLpm;
    EXPECT_NEAR(fp::speed_for_flow_rad_s(kParams, q) / fp::kRadSPerRpm / r.speed_rpm, 1.0, 0.01) << r.flow_lpm;
    EXPECT_NEAR(fp::outlet_pressure_for_flow_Pa(kParams, q) / 1e6 / r.Po_MPa, 1.0, 0.02) << r.flow_lpm;
  }
}

TEST(AlgebraicOutlet, SolvesFlowBalance) {
  const fp::PumpModel pump(kParams);
  for (double Qt : {-2e-4, -1e-6, 0.0, 1e-6, 5e-5, 3e-4, 1.04e-3, 2e-3}) {
    const double Po = pump.algebraic_outlet_pressure_Pa(Qt);
    const double residual = Qt - pump.leakage_flow_m3_s(Po) - pump.outlet_flow_m3_s(Po);
    EXPECT_LT(std::fabs(residual), 1e-12) << Qt;
  }
}
