#pragma once
// What every controller gets each current-loop step, and what it returns.
#include "fuelpump/core/models.hpp"
#include "fuelpump/core/observer.hpp"

namespace fuelpump::core {

template <typename T>
struct FastInputs {
  T id_A;
  T iq_A;
  MechanicalEstimate<T> mech;
  T u_limit_V;     // circle limit available to d-q this step
  T iq_limit_A;    // sqrt(Imax^2 - id^2)
};

template <typename T>
struct VoltageCommand {
  T ud_V;
  T uq_V;
  T demand_V;      // |u_dq| before the limit
  bool limited;
};

template <typename T>
constexpr VoltageCommand<T> limited_command(T ud_V, T uq_V, T vmax_V) {
  VoltageCommand<T> c{ud_V, uq_V, sqrt_of(ud_V * ud_V + uq_V * uq_V), false};
  c.limited = limit_dq(c.ud_V, c.uq_V, vmax_V);
  return c;
}

// Current limit for controllers that command voltage directly (SMC, PASMC):
// the q voltage is bounded so that the nominal model's one-step prediction of
// iq stays within +-iq_limit. Returns true when the bound acted.
template <typename T>
constexpr bool bound_uq_for_current(const MotorModel<T>& m, const FastInputs<T>& in, T period_s, T& uq_V) {
  const T we = m.pole_pairs * in.mech.omega_rad_s;
  const T back_emf = m.R_ohm * in.iq_A + we * (m.L_H * in.id_A + m.psi_Wb);
  const T k = m.L_H / period_s;
  const T uq_hi = back_emf + k * (in.iq_limit_A - in.iq_A);
  const T uq_lo = back_emf + k * (-in.iq_limit_A - in.iq_A);
  const T bounded = clamp(uq_V, uq_lo, uq_hi);
  const bool acted = bounded != uq_V;
  uq_V = bounded;
  return acted;
}

}  // namespace fuelpump::core
