#pragma once
// Flow command to speed command, Eq.(11)-(12):
//   Po = Pt + rho Q^2 / (2 Cd^2 Ao^2)
//   omega = (Q + Cd At sqrt(2 (Po - Pi) / rho)) / displacement
// Po - Pi is negative below about 8.9 L/min (the outlet is then below the
// inlet boost pressure and the leakage runs backwards): the root keeps its sign.
#include "fuelpump/core/models.hpp"

namespace fuelpump::core {

template <typename T>
class FlowToSpeed {
 public:
  constexpr FlowToSpeed() = default;
  explicit FlowToSpeed(const PumpModel<T>& p)
      : k_leak_(p.Cd * p.At_m2 * sqrt_of(T(2) / p.rho_kg_m3)),
        c1_(p.rho_kg_m3 / (T(2) * p.Cd * p.Cd * p.Ao_m2 * p.Ao_m2)),
        c0_(p.Pt_Pa - p.Pi_Pa),
        inv_disp_(T(1) / p.displacement_m3_rad) {}

  T outlet_pressure_Pa(T flow_m3_s, const PumpModel<T>& p) const { return p.Pt_Pa + c1_ * flow_m3_s * flow_m3_s; }

  T speed_rad_s(T flow_m3_s) const {
    const T dp = c0_ + c1_ * flow_m3_s * flow_m3_s;  // Po - Pi
    const T leak = k_leak_ * sign_of(dp) * sqrt_of(abs_of(dp));
    return (flow_m3_s + leak) * inv_disp_;
  }

 private:
  T k_leak_{};
  T c1_{};
  T c0_{};
  T inv_disp_{};
};

}  // namespace fuelpump::core
