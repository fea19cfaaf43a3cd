#include "fuelpump/core/field_weakening.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace fc = fuelpump::core;

namespace {
double steady_voltage(const fc::MotorModel<double>& m, double omega, double id, double iq) {
  const double we = m.pole_pairs * omega;
  const double ud = m.R_ohm * id - we * m.L_H * iq;
  const double uq = m.R_ohm * iq + we * m.L_H * id + we * m.psi_Wb;
  return std::sqrt(ud * ud + uq * uq);
}
}  // namespace

TEST(FieldWeakening, NoneAtLowSpeed) {
  fc::MotorModel<double> m;
  fc::DriveLimits<double> lim;
  fc::FieldWeakening<double> fw;
  fw.reset();
  EXPECT_EQ(fw.update(m, lim, {}, 220.0, 8.0, 60.0, 152.8, 0.0), 0.0);
}

TEST(FieldWeakening, RatedPointVoltageAtTarget) {
  fc::MotorModel<double> m;
  fc::DriveLimits<double> lim;
  fc::FieldWeakening<double> fw;
  fw.reset();
  const double vlim = 270.0 / std::sqrt(3.0);
  const double omega = 628.0;
  const double iq = 23.0;
  EXPECT_GT(steady_voltage(m, omega, 0.0, iq), lim.fw_voltage_fraction * vlim);  // the problem
  const double id = fw.update(m, lim, {}, omega, iq, 0.0, vlim, 0.0);
  EXPECT_LT(id, 0.0);
  EXPECT_NEAR(steady_voltage(m, omega, id, iq), lim.fw_voltage_fraction * vlim, 1e-6);
}

TEST(FieldWeakening, TrimDeepensWhenDemandStaysHigh) {
  fc::MotorModel<double> m;
  fc::DriveLimits<double> lim;
  fc::FieldWeakening<double> fw;
  fw.reset();
  const double vlim = 155.0;
  const double first = fw.update(m, lim, {}, 628.0, 23.0, 150.0, vlim, 0.5e-3);
  double id = first;
  for (int k = 0; k < 20; ++k) id = fw.update(m, lim, {}, 628.0, 23.0, 150.0, vlim, 0.5e-3);
  EXPECT_LT(id, first);
  EXPECT_GE(id, lim.id_fw_min_A);
}
