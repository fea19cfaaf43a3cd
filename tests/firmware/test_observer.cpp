#include "fuelpump/core/observer.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <complex>

namespace fc = fuelpump::core;

TEST(Observer, ErrorDynamicsHaveTheTriplePole) {
  const double ts = 50e-6;
  const double pole = std::exp(-2.0 * 3.14159265358979 * 200.0 * ts);
  fc::SpeedObserver<double> obs;
  obs.configure(pole, ts);
  Eigen::Matrix3d phi;
  phi << 1, ts, 0.5 * ts * ts, 0, 1, ts, 0, 0, 1;
  Eigen::Vector3d l(obs.gain_theta(), obs.gain_omega(), obs.gain_dist());
  Eigen::RowVector3d h(1, 0, 0);
  const Eigen::Matrix3d err = (Eigen::Matrix3d::Identity() - l * h) * phi;
  // characteristic polynomial of err must be (z - pole)^3
  const Eigen::Vector3cd eig = err.eigenvalues();
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(std::abs(eig(i) - pole), 0.0, 2e-4) << eig(i);
  EXPECT_NEAR(err.trace(), 3.0 * pole, 1e-9);
  EXPECT_NEAR(err.determinant(), pole * pole * pole, 1e-9);
}

TEST(Observer, ConvergesOnConstantLoad) {
  const double ts = 50e-6;
  fc::MotorModel<double> m;
  fc::SpeedObserver<double> obs;
  obs.configure(std::exp(-2.0 * 3.14159265358979 * 200.0 * ts), ts);
  obs.reset(0.0, 300.0, 0.0);
  const double iq = 20.0;
  const double load_Nm = 10.0;
  double theta = 0.0;
  double omega = 300.0;
  fc::MechanicalEstimate<double> est{};
  for (int k = 0; k < 4000; ++k) {  // 0.2 s
    const double accel = (m.torque_constant_Nm_A() * iq - m.B_Nms * omega - load_Nm) / m.J_kgm2;
    theta += ts * omega + 0.5 * ts * ts * accel;
    omega += ts * accel;
    const double known = (m.torque_constant_Nm_A() * iq - m.B_Nms * est.omega_rad_s) / m.J_kgm2;
    est = obs.update(std::fmod(theta, 2.0 * 3.14159265358979), known, m);
  }
  const double accel = (m.torque_constant_Nm_A() * iq - m.B_Nms * omega - load_Nm) / m.J_kgm2;
  EXPECT_NEAR(est.omega_rad_s, omega, 1e-3 * omega);
  EXPECT_NEAR(est.accel_rad_s2, accel, 2.0);
  EXPECT_NEAR(est.load_torque_Nm, load_Nm, 0.01);
}
