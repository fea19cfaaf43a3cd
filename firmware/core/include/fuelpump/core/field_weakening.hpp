#pragma once
// Our answer to the rated-point voltage problem (NOTES.md): at 56 L/min the
// machine needs about 153.5 V of the 155.9 V a set can give with id = 0, which
// leaves nothing for transients. A negative id reference (field weakening of a
// surface-mounted machine) buys voltage headroom at a small copper-loss cost.
//
// Feedforward: the steady-state voltage equations
//   ud = R id - we L iq,  uq = R iq + we L id + we psi
// solved for the id closest to zero that keeps |u_dq| at fw_voltage_fraction of
// the limit; plus a slow integral trim on the measured voltage demand, which
// corrects the feedforward when the machine's psi or L is not the nominal one.
#include "fuelpump/core/models.hpp"

namespace fuelpump::core {

template <typename T>
class FieldWeakening {
 public:
  struct Gains {
    T trim_rate_A_per_Vs = T(200);  // id trim per volt of excess demand per second (loop gain ~600 1/s at rated speed)
  };

  void reset() { trim_A_ = T(0); }

  // Called at the slow rate. |u_dq| demanded averaged over the last slow period.
  T update(const MotorModel<T>& m, const DriveLimits<T>& lim, const Gains& g, T omega_m_rad_s, T iq_A,
           T u_demand_V, T u_limit_V, T period_s) {
    const T we = m.pole_pairs * omega_m_rad_s;
    const T target = lim.fw_voltage_fraction * u_limit_V;
    const T a = m.R_ohm * m.R_ohm + we * we * m.L_H * m.L_H;
    const T b = T(2) * we * we * m.L_H * m.psi_Wb;
    const T rq = m.R_ohm * iq_A + we * m.psi_Wb;
    const T c = we * we * m.L_H * m.L_H * iq_A * iq_A + rq * rq - target * target;
    T id_ff = T(0);
    if (c > T(0)) {
      const T disc = b * b - T(4) * a * c;
      id_ff = disc > T(0) ? (-b + sqrt_of(disc)) / (T(2) * a) : -b / (T(2) * a);
    }
    // Trim: integrate the excess of demand over the target (negative id when too high),
    // released again when the demand falls below it.
    trim_A_ -= g.trim_rate_A_per_Vs * (u_demand_V - target) * period_s;
    const T lo = lim.id_fw_min_A - id_ff;
    trim_A_ = clamp(trim_A_, lo, -id_ff);  // id_ref stays within [id_fw_min, 0]
    return clamp(id_ff + trim_A_, lim.id_fw_min_A, T(0));
  }

  T trim_A() const { return trim_A_; }

 private:
  T trim_A_{};
};

}  // namespace fuelpump::core
