#pragma once
// Nominal models the controller is designed on (paper Table 1 and Table 2).
// The plant emulator has its own copy of the physics; the two never share code,
// so a parameter error on the plant side is a real model error here.
#include "fuelpump/core/scalar_math.hpp"

namespace fuelpump::core {

template <typename T>
struct MotorModel {
  T R_ohm = T(0.5);          // Table 1
  T L_H = T(1.2e-3);         // Table 1 (Ld = Lq, surface-mounted)
  T Lz_H = T(0.25e-3);       // x-y leakage inductance: not in the paper, our assumption
  T psi_Wb = T(0.05);        // Table 1
  T J_kgm2 = T(0.00084);     // Table 1 (motor and pump together)
  T B_Nms = T(0.00002);      // Table 1
  T pole_pairs = T(4);       // Table 1
  constexpr T torque_constant_Nm_A() const { return T(3) * pole_pairs * psi_Wb; }  // Eq.(2)
};

// Gear pump constants reduced to what Eq.(11)-(12) need.
template <typename T>
struct PumpModel {
  // Displacement per radian: Bw (Ra^2 - Rc^2 - Pb^2/12), Eq.(7) with 2 pi n = omega.
  // Bw 18 mm, Ra 20.5 mm, Rc 18 mm, Pb = pi m cos20 = 7.3803 mm (NOTES.md).
  T displacement_m3_rad = T(0.018 * (0.0205 * 0.0205 - 0.018 * 0.018 - 0.0073803 * 0.0073803 / 12.0));
  T Cd = T(0.7);
  T rho_kg_m3 = T(780);
  T At_m2 = T(1.051e-6);
  T Ao_m2 = T(9.368e-6);
  T Pt_Pa = T(0.1e6);
  T Pi_Pa = T(0.3e6);
};

// What the drive may ask of the hardware.
template <typename T>
struct DriveLimits {
  T current_max_A = T(60);          // peak phase current amplitude: 2.6x the rated 23 A, our assumption
  T id_fw_min_A = T(-30);           // deepest field weakening allowed
  T modulation_margin = T(0.98);    // of vdc/sqrt(3): room for dead time and x-y control
  T fw_voltage_fraction = T(0.90);  // field weakening keeps steady |u_dq| below this share of the limit
  T xy_voltage_max_V = T(10);       // budget for the x-y current regulators
};

}  // namespace fuelpump::core
