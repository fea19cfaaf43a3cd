// VSD and Park transforms (transforms.hpp).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "fuelpump/plant/params.hpp"
#include "fuelpump/plant/transforms.hpp"

namespace fp = fuelpump::plant;

namespace {
constexpr double kTol = 1e-12;
constexpr std::uint64_t kSeed = 12345;

fp::PhaseArray random_phases(std::mt19937_64& g, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  fp::PhaseArray v{};
  for (double& x : v) x = u(g);
  return v;
}

// Zero-sum per set (isolated neutrals).
fp::PhaseArray random_isolated_neutral_currents(std::mt19937_64& g, double scale) {
  fp::PhaseArray i = random_phases(g, scale);
  for (std::size_t set = 0; set < 2; ++set) {
    const double mean = (i[3 * set] + i[3 * set + 1] + i[3 * set + 2]) / 3.0;
    for (std::size_t k = 3 * set; k < 3 * set + 3; ++k) i[k] -= mean;
  }
  return i;
}

Eigen::Matrix<double, 6, 6> forward_matrix() {
  Eigen::Matrix<double, 6, 6> T;
  for (std::size_t c = 0; c < fp::kPhases; ++c) {
    fp::PhaseArray e{};
    e[c] = 1.0;
    const fp::VsdVector r = fp::vsd_forward(e);
    const Eigen::Index col = static_cast<Eigen::Index>(c);
    T(0, col) = r.alpha;
    T(1, col) = r.beta;
    T(2, col) = r.x;
    T(3, col) = r.y;
    T(4, col) = r.zero1;
    T(5, col) = r.zero2;
  }
  return T;
}

Eigen::Matrix<double, 6, 6> inverse_matrix() {
  Eigen::Matrix<double, 6, 6> Ti;
  for (Eigen::Index c = 0; c < 6; ++c) {
    fp::VsdVector s;
    double* comp[6] = {&s.alpha, &s.beta, &s.x, &s.y, &s.zero1, &s.zero2};
    *comp[c] = 1.0;
    const fp::PhaseArray v = fp::vsd_inverse(s);
    for (std::size_t k = 0; k < fp::kPhases; ++k) Ti(static_cast<Eigen::Index>(k), c) = v[k];
  }
  return Ti;
}
}  // namespace

TEST(Transforms, AxisTablesMatchPhaseAngles) {
  for (std::size_t k = 0; k < fp::kPhases; ++k) {
    const double th = fp::kPhaseAxis_rad[k];
    EXPECT_NEAR(fp::kCosAxis[k], std::cos(th), kTol) << k;
    EXPECT_NEAR(fp::kSinAxis[k], std::sin(th), kTol) << k;
    EXPECT_NEAR(fp::kCos5Axis[k], std::cos(5.0 * th), kTol) << k;
    EXPECT_NEAR(fp::kSin5Axis[k], std::sin(5.0 * th), kTol) << k;
  }
}

TEST(Transforms, VsdMatrixTimesInverseIsIdentity) {
  const Eigen::Matrix<double, 6, 6> P = forward_matrix() * inverse_matrix();
  EXPECT_LT((P - Eigen::Matrix<double, 6, 6>::Identity()).cwiseAbs().maxCoeff(), kTol);
}

TEST(Transforms, PhaseToVsdToPhaseRoundTrip) {
  std::mt19937_64 g(kSeed);
  for (int n = 0; n < 100; ++n) {
    const fp::PhaseArray v = random_phases(g, 300.0);
    const fp::PhaseArray back = fp::vsd_inverse(fp::vsd_forward(v));
    for (std::size_t k = 0; k < fp::kPhases; ++k) EXPECT_NEAR(back[k], v[k], 300.0 * kTol);
  }
}

TEST(Transforms, DqAlphaBetaRoundTrip) {
  std::mt19937_64 g(kSeed);
  std::uniform_real_distribution<double> u(-100.0, 100.0);
  std::uniform_real_distribution<double> ang(-50.0, 50.0);
  for (int n = 0; n < 100; ++n) {
    const fp::Dq dq{u(g), u(g)};
    const double th = ang(g);
    const fp::Dq back = fp::park(fp::inverse_park(dq, th), th);
    EXPECT_NEAR(back.d, dq.d, 100.0 * kTol);
    EXPECT_NEAR(back.q, dq.q, 100.0 * kTol);
    const fp::AlphaBeta ab{u(g), u(g)};
    const fp::AlphaBeta ab2 = fp::inverse_park(fp::park(ab, th), th);
    EXPECT_NEAR(ab2.alpha, ab.alpha, 100.0 * kTol);
    EXPECT_NEAR(ab2.beta, ab.beta, 100.0 * kTol);
  }
}

TEST(Transforms, BalancedSinusoidMapsToDqMagnitudeAndZeroXy) {
  constexpr double kAmplitude_A = 23.0;
  constexpr double kPhase_rad = 0.3;
  for (int n = 0; n < 36; ++n) {
    const double wt = 0.1745 * n;
    fp::PhaseArray i{};
    for (std::size_t k = 0; k < fp::kPhases; ++k) i[k] = kAmplitude_A * std::cos(wt + kPhase_rad - fp::kPhaseAxis_rad[k]);
    const fp::VsdVector s = fp::vsd_forward(i);
    const fp::Dq dq = fp::park(fp::AlphaBeta{s.alpha, s.beta}, wt);  // rotor frame turning with the field
    EXPECT_NEAR(std::hypot(dq.d, dq.q), kAmplitude_A, 1e-11);
    EXPECT_NEAR(dq.d, kAmplitude_A * std::cos(kPhase_rad), 1e-11);
    EXPECT_NEAR(dq.q, kAmplitude_A * std::sin(kPhase_rad), 1e-11);
    EXPECT_NEAR(s.x, 0.0, 1e-11);
    EXPECT_NEAR(s.y, 0.0, 1e-11);
    EXPECT_NEAR(s.zero1, 0.0, 1e-11);
    EXPECT_NEAR(s.zero2, 0.0, 1e-11);
  }
}

TEST(Transforms, FifthHarmonicMapsToXyOnly) {
  constexpr double kAmplitude_A = 4.0;
  for (int n = 0; n < 36; ++n) {
    const double wt = 0.1745 * n;
    fp::PhaseArray i{};
    for (std::size_t k = 0; k < fp::kPhases; ++k) i[k] = kAmplitude_A * std::cos(5.0 * (wt - fp::kPhaseAxis_rad[k]));
    const fp::VsdVector s = fp::vsd_forward(i);
    EXPECT_NEAR(s.alpha, 0.0, 1e-11);
    EXPECT_NEAR(s.beta, 0.0, 1e-11);
    EXPECT_NEAR(std::hypot(s.x, s.y), kAmplitude_A, 1e-11);
  }
}

TEST(Transforms, PowerIsThreeTimesDqPlusXyPower) {
  std::mt19937_64 g(kSeed);
  std::uniform_real_distribution<double> ang(0.0, fp::kTwoPi);
  for (int n = 0; n < 100; ++n) {
    const fp::PhaseArray v = random_phases(g, 200.0);  // any voltages, common mode included
    const fp::PhaseArray i = random_isolated_neutral_currents(g, 30.0);
    const double th_e = ang(g);
    double p_phase = 0.0;
    for (std::size_t k = 0; k < fp::kPhases; ++k) p_phase += v[k] * i[k];
    const fp::VsdVector sv = fp::vsd_forward(v);
    const fp::VsdVector si = fp::vsd_forward(i);
    const fp::Dq u = fp::park(fp::AlphaBeta{sv.alpha, sv.beta}, th_e);
    const fp::Dq c = fp::park(fp::AlphaBeta{si.alpha, si.beta}, th_e);
    const double p_vsd = 3.0 * (u.d * c.d + u.q * c.q + sv.x * si.x + sv.y * si.y);
    EXPECT_NEAR(p_phase, p_vsd, 1e-9);
  }
}
