#pragma once
// Feedback linearisation of the six-phase PMSM, Eq.(14)-(19), outputs
// y1 = id and y2 = omega_m:  [did/dt; d2omega/dt2] = F(x) + G(x) u.
#include "fuelpump/core/models.hpp"

namespace fuelpump::core {

template <typename T>
struct FlTerms {
  T F1;   // Lf h1, A/s
  T F2;   // Lf^2 h2, rad/s^3
  T G11;  // Lg1 h1 = 1/L, A/(V s)
  T G22;  // Lg2 Lf h2 = 3 p psi / (J L), rad/(V s^3)
  T z3;   // Lf h2 = (3 p psi iq - B omega)/J, rad/s^2 (Eq.(16)): acceleration without load
};

template <typename T>
constexpr FlTerms<T> fl_terms(const MotorModel<T>& m, T id_A, T iq_A, T omega_rad_s) {
  const T p = m.pole_pairs;
  const T kt = m.torque_constant_Nm_A();
  const T inv_L = T(1) / m.L_H;
  const T inv_J = T(1) / m.J_kgm2;
  const T r_over_l = m.R_ohm * inv_L;
  const T b_over_j = m.B_Nms * inv_J;
  FlTerms<T> f{};
  f.F1 = -r_over_l * id_A + p * omega_rad_s * iq_A;  // Eq.(14)
  // Eq.(14): Lf^2 h2 = -(3p psi R/(J L) + 3 p psi B/J^2) iq + (B^2/J^2 - 3 p^2 psi^2/(J L)) omega
  //                    - 3 p^2 psi omega id / J
  const T kt_over_j = kt * inv_J;
  f.F2 = -(kt_over_j * r_over_l + kt_over_j * b_over_j) * iq_A +
         (b_over_j * b_over_j - kt_over_j * p * m.psi_Wb * inv_L) * omega_rad_s -
         kt_over_j * p * omega_rad_s * id_A;
  f.G11 = inv_L;
  f.G22 = kt_over_j * inv_L;
  f.z3 = kt_over_j * iq_A - b_over_j * omega_rad_s;
  return f;
}

}  // namespace fuelpump::core
