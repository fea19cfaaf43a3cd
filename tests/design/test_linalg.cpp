// Building blocks: matrix exponential, ZOH, SDA and its failure reports.
#include "fuelpump/design/linalg.hpp"

#include <gtest/gtest.h>
#include <unsupported/Eigen/MatrixFunctions>

#include <cmath>
#include <functional>

namespace fd = fuelpump::design;
using Eigen::MatrixXd;

namespace {

double rel_err(const MatrixXd& a, const MatrixXd& b) { return (a - b).norm() / b.norm(); }

MatrixXd drive_A() {
  MatrixXd A = MatrixXd::Zero(3, 3);
  A(1, 2) = 1.0;
  return A;
}

MatrixXd drive_B() {
  MatrixXd B = MatrixXd::Zero(3, 2);
  B(0, 0) = 1.0;
  B(2, 1) = 1.0;
  return B;
}

fd::DesignError::Kind kind_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const fd::DesignError& e) {
    return e.kind();
  }
  ADD_FAILURE() << "no DesignError thrown";
  return fd::DesignError::Kind::InvalidInput;
}

}  // namespace

TEST(Expm, RotationGeneratorMatchesClosedForm) {
  // exp([[0, -w], [w, 0]] t) is a rotation by w t; 7 rad needs scaling and squaring.
  const double th = 7.0;
  MatrixXd A(2, 2);
  A << 0.0, -th, th, 0.0;
  MatrixXd R(2, 2);
  R << std::cos(th), -std::sin(th), std::sin(th), std::cos(th);
  EXPECT_LT(rel_err(fd::expm(A), R), 1e-14);
}

TEST(Expm, MatchesEigenMatrixFunctionsOnNonNormalMatrix) {
  MatrixXd A(4, 4);
  A << -1.0, 3.0, 0.5, 0.0,  //
      0.2, -2.0, 1.0, 4.0,   //
      0.0, 0.0, -0.5, 2.0,   //
      1.5, -0.3, 0.0, -3.0;
  const MatrixXd ref = A.exp();  // Eigen unsupported MatrixFunctions, independent oracle
  EXPECT_LT(rel_err(fd::expm(A), ref), 1e-13);
}

TEST(Zoh, DriveModelMatchesIntegratorChainClosedForm) {
  for (const double Ts : {1e-5, 1e-4, 0.5e-3, 1e-3, 1e-2}) {
    const fd::ZohModel m = fd::zoh_discretise(drive_A(), drive_B(), Ts);
    MatrixXd Phi = MatrixXd::Identity(3, 3);
    Phi(1, 2) = Ts;
    MatrixXd Gamma = MatrixXd::Zero(3, 2);
    Gamma(0, 0) = Ts;
    Gamma(1, 1) = Ts * Ts / 2.0;
    Gamma(2, 1) = Ts;
    EXPECT_LT(rel_err(m.Phi, Phi), 1e-15) << "Ts = " << Ts;
    EXPECT_LT(rel_err(m.Gamma, Gamma), 1e-15) << "Ts = " << Ts;
    EXPECT_NEAR(m.Gamma(1, 1), Ts * Ts / 2.0, 1e-15 * Ts * Ts) << "Ts = " << Ts;
  }
}

TEST(Zoh, GeneralSystemMatchesIntegralOfExponential) {
  // Gamma = A^-1 (Phi - I) B for invertible A.
  MatrixXd A(2, 2);
  A << -3.0, 1.0, -2.0, -0.5;
  MatrixXd B(2, 1);
  B << 1.0, 2.0;
  const double Ts = 0.05;
  const fd::ZohModel m = fd::zoh_discretise(A, B, Ts);
  const MatrixXd Phi = (A * Ts).exp();
  const MatrixXd Gamma = A.lu().solve((Phi - MatrixXd::Identity(2, 2)) * B);
  EXPECT_LT(rel_err(m.Phi, Phi), 1e-14);
  EXPECT_LT(rel_err(m.Gamma, Gamma), 1e-13);
}

TEST(Sda, ScalarDareMatchesClosedForm) {
  // p = a^2 p - a^2 p^2 b^2 / (r + b^2 p) + q  ->  b^2 p^2 + (r - a^2 r - q b^2) p - q r = 0
  const double a = 1.2, b = 0.7, q = 2.0, r = 0.3;
  const double bb = b * b;
  const double c1 = r - a * a * r - q * bb;
  const double p = (-c1 + std::sqrt(c1 * c1 + 4.0 * bb * q * r)) / (2.0 * bb);
  const fd::DareSolution s = fd::solve_dare_sda(MatrixXd::Constant(1, 1, a), MatrixXd::Constant(1, 1, b),
                                                MatrixXd::Constant(1, 1, q), MatrixXd::Constant(1, 1, r));
  EXPECT_NEAR(s.P(0, 0), p, 1e-13 * p);
}

TEST(Sda, RejectsNonStabilisablePair) {
  MatrixXd A(2, 2);
  A << 1.5, 0.0, 0.0, 0.5;  // the mode at 1.5 is not reachable from B
  MatrixXd B(2, 1);
  B << 0.0, 1.0;
  EXPECT_EQ(kind_of([&] {
              fd::solve_dare_sda(A, B, MatrixXd::Identity(2, 2), MatrixXd::Identity(1, 1));
            }),
            fd::DesignError::Kind::NotStabilisable);
}

TEST(Sda, RejectsUndetectablePair) {
  MatrixXd A(2, 2);
  A << 1.0, 0.0, 0.0, 0.5;  // the integrator mode is not weighted by Q
  const MatrixXd B = MatrixXd::Identity(2, 2);
  MatrixXd Q = MatrixXd::Zero(2, 2);
  Q(1, 1) = 1.0;
  EXPECT_EQ(kind_of([&] { fd::solve_dare_sda(A, B, Q, MatrixXd::Identity(2, 2)); }),
            fd::DesignError::Kind::NotDetectable);
}

TEST(Sda, ReportsNonConvergenceAtIterationCap) {
  fd::DareOptions opt;
  opt.max_iterations = 1;
  MatrixXd A(2, 2);
  A << 1.0, 1.0, 0.0, 1.0;
  MatrixXd B(2, 1);
  B << 0.5, 1.0;
  EXPECT_EQ(kind_of([&] {
              fd::solve_dare_sda(A, B, MatrixXd::Identity(2, 2), MatrixXd::Identity(1, 1), opt);
            }),
            fd::DesignError::Kind::NoConvergence);
}

TEST(Sda, RejectsIndefiniteR) {
  MatrixXd R(1, 1);
  R << 0.0;
  EXPECT_EQ(kind_of([&] {
              fd::solve_dare_sda(MatrixXd::Identity(1, 1), MatrixXd::Identity(1, 1),
                                 MatrixXd::Identity(1, 1), R);
            }),
            fd::DesignError::Kind::InvalidInput);
}
