#pragma once
// Classic sliding-mode feedback linearisation, the paper's section 3 baseline:
//   e = yd - y, s1 = e1 + beta1 int(e1), s2 = de2 + beta2 e2
//   v1 = dyd1 + beta1 e1 + rho1 s1 + eta1 sgn(s1)
//   v2 = ddyd2 + beta2 de2 + rho2 s2 + eta2 sgn(s2),   u = G^-1 (v - F)
// with de2 from the measured acceleration (the observer's, load included):
// the load then enters the sliding dynamics as D = B TL/J^2 - dTL/dt / J of
// Eq.(20)-(21), the ripple the switching gain has to carry, as the paper says.
// A boundary layer is available but off by default (the printed law).
#include "fuelpump/core/controller_io.hpp"
#include "fuelpump/core/feedback_linearization.hpp"

namespace fuelpump::core {

template <typename T>
struct SmcGains {
  T beta1 = T(50), beta2 = T(80);       // section 3
  T rho1 = T(10), rho2 = T(30);         // section 3
  T eta1 = T(1.2e5), eta2 = T(5e7);     // section 3
  T layer1_A = T(0);                    // 0: pure sgn as printed
  T layer2_rad_s2 = T(0);
};

template <typename T>
struct SmcReference {
  T id_A, did_A_s;
  T omega_rad_s, domega_rad_s2, ddomega_rad_s3;
};

template <typename T>
class Smc {
 public:
  void configure(const MotorModel<T>& motor, const SmcGains<T>& g, T fast_period_s) {
    motor_ = motor;
    g_ = g;
    tf_ = fast_period_s;
  }
  void reset() {
    int1_ = T(0);
    uq_error_.reset();
  }

  VoltageCommand<T> fast_step(const FastInputs<T>& in, const SmcReference<T>& r) {
    const FlTerms<T> fl = fl_terms(motor_, in.id_A, in.iq_A, in.mech.omega_rad_s);
    const T e1 = r.id_A - in.id_A;
    const T e2 = r.omega_rad_s - in.mech.omega_rad_s;
    const T de2 = r.domega_rad_s2 - in.mech.accel_rad_s2;
    const T s1 = e1 + g_.beta1 * int1_;
    const T s2 = de2 + g_.beta2 * e2;
    const T v1 = r.did_A_s + g_.beta1 * e1 + g_.rho1 * s1 + g_.eta1 * switching(s1, g_.layer1_A);
    const T v2 = r.ddomega_rad_s3 + g_.beta2 * de2 + g_.rho2 * s2 + g_.eta2 * switching(s2, g_.layer2_rad_s2);
    const T ud = (v1 - fl.F1) / fl.G11;
    const T uq = (v2 - fl.F2) / fl.G22;
    T uq_bounded = uq;
    const UqWindow<T> uq_window = uq_error_.window(motor_, in, tf_);
    const bool current_limited = bound_uq_for_current(uq_window, uq_bounded);
    VoltageCommand<T> cmd = current_safe_command(ud, uq_bounded, uq_window, in.u_limit_V);
    uq_error_.applied(cmd.uq_V);
    cmd.demand_V = sqrt_of(ud * ud + uq * uq);
    if (!cmd.limited && !current_limited) int1_ += tf_ * e1;
    s_[0] = s1;
    s_[1] = s2;
    return cmd;
  }

  T s1() const { return s_[0]; }
  T s2() const { return s_[1]; }

 private:
  static T switching(T s, T layer) { return layer > T(0) ? sat(s / layer) : sign_of(s); }
  MotorModel<T> motor_{};
  SmcGains<T> g_{};
  T tf_{};
  T int1_{};
  T s_[2]{};
  UqModelError<T> uq_error_{};  // the current bound's measured model error
};

}  // namespace fuelpump::core
