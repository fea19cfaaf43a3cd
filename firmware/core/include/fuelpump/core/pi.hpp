#pragma once
// Cascaded PI, the paper's section 3 baseline: speed PI (slow loop) giving the
// q current reference, d and q current PIs (fast loop), no decoupling.
// The printed gains kP = [0.01, 0.05], kI = [5, 0.8] do not name their loops.
// Our reading (README, "PI gains"): speed loop kP = 0.01 A/(rad/s),
// kI = 5 A/rad; current loops kP = 0.05, kI = 0.8 per unit of the bus
// voltage, i.e. 13.5 V/A and 216 V/(A s) at 270 V. The other pairing (speed
// 0.05/0.8, current 0.01/5 pu) gives a 0.19 s rise time and no overshoot,
// against the paper's 0.09 s and its "large overshoot" of PI; this one gives
// the overshoot. Anti-windup by conditional integration on both levels.
#include "fuelpump/core/controller_io.hpp"

namespace fuelpump::core {

template <typename T>
struct PiGains {
  T speed_kp_A_s_rad = T(0.01);
  T speed_ki_A_rad = T(5);
  T current_kp_pu = T(0.05);   // times vdc -> V/A
  T current_ki_pu = T(0.8);    // times vdc -> V/(A s)
};

template <typename T>
class CascadedPi {
 public:
  void configure(const PiGains<T>& g, T fast_period_s, T slow_period_s) {
    g_ = g;
    tf_ = fast_period_s;
    ts_ = slow_period_s;
  }
  // Bumpless start from steady state.
  void reset(T iq_A, T ud_V, T uq_V) {
    speed_int_A_ = iq_A;
    iq_ref_A_ = iq_A;
    int_d_V_ = ud_V;
    int_q_V_ = uq_V;
  }

  void slow_step(T omega_ref_rad_s, T omega_rad_s, T iq_limit_A) {
    const T e = omega_ref_rad_s - omega_rad_s;
    const T unclamped = g_.speed_kp_A_s_rad * e + speed_int_A_;
    iq_ref_A_ = clamp(unclamped, -iq_limit_A, iq_limit_A);
    const bool winding = (unclamped != iq_ref_A_) && (sign_of(e) == sign_of(unclamped));
    if (!winding) speed_int_A_ += g_.speed_ki_A_rad * ts_ * e;
  }

  VoltageCommand<T> fast_step(const FastInputs<T>& in, T id_ref_A, T vdc_V) {
    const T kp = g_.current_kp_pu * vdc_V;
    const T ki = g_.current_ki_pu * vdc_V;
    const T iq_ref = clamp(iq_ref_A_, -in.iq_limit_A, in.iq_limit_A);
    const T ed = id_ref_A - in.id_A;
    const T eq = iq_ref - in.iq_A;
    VoltageCommand<T> cmd = limited_command(kp * ed + int_d_V_, kp * eq + int_q_V_, in.u_limit_V);
    if (!cmd.limited) {
      int_d_V_ += ki * tf_ * ed;
      int_q_V_ += ki * tf_ * eq;
    }
    return cmd;
  }

  T iq_ref_A() const { return iq_ref_A_; }

 private:
  PiGains<T> g_{};
  T tf_{}, ts_{};
  T speed_int_A_{};
  T iq_ref_A_{};
  T int_d_V_{}, int_q_V_{};
};

}  // namespace fuelpump::core
