#pragma once
// PASMC: preview LQ servo (slow loop) on a nominal linear reference model, and
// adaptive sliding-mode feedback linearisation (fast loop) that makes the
// machine follow that model (paper section 2).
//
// Slow loop, Eq.(30)-(36) discretised (tools/design): the servo drives the
// reference model z_m = [ym1, ym2, ym3] = [id, omega, domega/dt] so that
// y_m tracks the previewed reference; its output v is held for N fast steps.
// Fast loop, Eq.(23)-(28): the model integrates v exactly; the surfaces
//   s1 = em1 + alpha1 int(em1)                            Eq.(25)
//   s2 = dem2 + alpha2 em2 + lambda2 int(em2)             Eq.(25) + integral term (ours)
// and the law u = -G^-1 [phi + k s + (eps + gamma |phi|) sat(s / layer)]  Eq.(27)
// with adaptive eps, gamma (Eq.(28)) bounded by a dead zone and projection.
//
// Where this departs from the printed equations, and why (docs in README):
// - sgn(s) is sat(s/layer): at 20 kHz a pure sign chatters by eps*Ts.
// - s2 has an integral of em2: a constant linearisation error d in the
//   d2omega/dt2 channel (a 10 % flux error is about 8e6 rad/s^3 at rated
//   speed) would otherwise leave em2 = d / (k2 alpha2); with the printed
//   k2 = 30, alpha2 = 80 that is thousands of rad/s.
// - Eq.(28) in SI units jumps gamma2 by about 1e4 on the first sample
//   (|phi2| is ~1e8 rad/s^3): adaptation runs only outside a dead zone, only
//   while the voltage is not limited, and is projected onto [0, max].
// - Voltage limit: the model is driven by the v that the limited voltage
//   actually realises (back-calculation), so model and machine cannot drift
//   apart, and the servo's velocity-form accumulator restarts from it.
// - Current limit: the model's acceleration is bounded by what Imax can give
//   against the estimated load, and the q voltage by a one-step prediction of
//   iq corrected by that prediction's measured error (UqModelError,
//   controller_io.hpp: so it also holds when the machine's flux is not the model's);
//   the realised v is back-calculated through both limits.
#include <cstddef>
#include <cstdint>

#include "fuelpump/core/controller_io.hpp"
#include "fuelpump/core/feedback_linearization.hpp"
#include "fuelpump/core/preview_gains.hpp"
#include "fuelpump/core/reference.hpp"

namespace fuelpump::core {

template <typename T>
struct PasmcGains {
  T alpha1 = T(500);      // 1/s
  T alpha2 = T(600);      // 1/s
  T lambda2 = T(90000);   // 1/s^2 (double pole of em2 at 300 rad/s)
  T k1 = T(2000);         // 1/s
  T k2 = T(2000);         // 1/s
  T layer1_A = T(0.5);          // boundary layer of s1
  T layer2_rad_s2 = T(200);     // boundary layer of s2
  T k_eps1 = T(1);        // Eq.(28) rates (per s of |s|)
  T k_eps2 = T(10);
  T k_gam1 = T(2e-6);
  T k_gam2 = T(1e-9);
  T eps1_max = T(200);          // A/s
  T eps2_max = T(2e4);          // rad/s^3
  T gam1_max = T(0.1);
  T gam2_max = T(0.05);
  T em2_max_rad_s = T(50);      // backstop: largest model-to-machine speed gap (8 % of rated)
};

template <typename T>
struct PasmcTelemetry {
  T ym_id_A, ym_omega_rad_s, ym_accel_rad_s2;
  T v1, v2;
  T s1, s2;
  T eps1, eps2, gam1, gam2;
};

template <typename T>
class Pasmc {
 public:
  void configure(const MotorModel<T>& motor, const PreviewGains<T>& preview, const PasmcGains<T>& gains,
                 T fast_period_s, std::uint32_t fast_per_slow) {
    motor_ = motor;
    pg_ = preview;
    g_ = gains;
    tf_ = fast_period_s;
    inv_n_ = T(1) / static_cast<T>(fast_per_slow);
  }

  // Start in steady state: model on the machine, servo at rest.
  void reset(T id_A, T omega_rad_s, T accel_rad_s2) {
    ym1_ = id_A;
    ym2_ = omega_rad_s;
    ym3_ = accel_rad_s2;
    z_prev_[0] = ym1_;
    z_prev_[1] = ym2_;
    z_prev_[2] = ym3_;
    v_[0] = v_[1] = T(0);
    v_sum_[0] = v_sum_[1] = T(0);
    int1_ = int2_ = T(0);
    eps_[0] = eps_[1] = gam_[0] = gam_[1] = T(0);
    s_[0] = s_[1] = T(0);
    uq_error_.reset();
  }

  // Slow loop: one step of the preview servo on the reference model.
  void slow_step(const ReferenceWindow<T>& w, T id_ref_A) {
    const T z[3] = {ym1_, ym2_, ym3_};
    const T e[2] = {ym1_ - id_ref_A, ym2_ - w.omega_rad_s[0]};
    T dz[3];
    for (int i = 0; i < 3; ++i) {
      dz[i] = z[i] - z_prev_[i];
      z_prev_[i] = z[i];
    }
    T dv[2];
    for (int r = 0; r < 2; ++r) {
      T acc = pg_.Fe[r][0] * e[0] + pg_.Fe[r][1] * e[1];
      acc += pg_.Fz[r][0] * dz[0] + pg_.Fz[r][1] * dz[1] + pg_.Fz[r][2] * dz[2];
      for (std::size_t j = 1; j <= pg_.preview_steps; ++j) {
        // id has no preview (the field-weakening reference is computed now)
        acc += pg_.Fp[j - 1][r][1] * (w.omega_rad_s[j] - w.omega_rad_s[j - 1]);
      }
      dv[r] = acc;
    }
    // velocity form restarted from what the fast loop actually realised
    v_[0] = v_sum_[0] * inv_n_ + dv[0];
    v_[1] = v_sum_[1] * inv_n_ + dv[1];
    v_sum_[0] = v_sum_[1] = T(0);
  }

  VoltageCommand<T> fast_step(const FastInputs<T>& in) {
    const MotorModel<T>& m = motor_;
    const T kt = m.torque_constant_Nm_A();
    const T inv_j = T(1) / m.J_kgm2;
    // current limit on the model's acceleration
    const T a_hi = (kt * in.iq_limit_A - m.B_Nms * ym2_ - in.mech.load_torque_Nm) * inv_j;
    const T a_lo = (-kt * in.iq_limit_A - m.B_Nms * ym2_ - in.mech.load_torque_Nm) * inv_j;
    T v1 = v_[0];
    T v2 = accel_bounded_rate(v_[1], a_lo, a_hi);

    const T em1 = in.id_A - ym1_;
    const T em2 = in.mech.omega_rad_s - ym2_;
    const T dem2 = in.mech.accel_rad_s2 - ym3_;
    s_[0] = em1 + g_.alpha1 * int1_;
    s_[1] = dem2 + g_.alpha2 * em2 + g_.lambda2 * int2_;

    const FlTerms<T> fl = fl_terms(m, in.id_A, in.iq_A, in.mech.omega_rad_s);
    const T phi1 = fl.F1 - v1 + g_.alpha1 * em1;
    const T phi2 = fl.F2 - v2 + g_.alpha2 * dem2 + g_.lambda2 * em2;
    const T sw1 = (eps_[0] + gam_[0] * abs_of(phi1)) * sat(s_[0] / g_.layer1_A);
    const T sw2 = (eps_[1] + gam_[1] * abs_of(phi2)) * sat(s_[1] / g_.layer2_rad_s2);
    const T u1 = -(phi1 + g_.k1 * s_[0] + sw1) / fl.G11;  // Eq.(27)
    const T u2 = -(phi2 + g_.k2 * s_[1] + sw2) / fl.G22;

    T uq_bounded = u2;
    const UqWindow<T> uq_window = uq_error_.window(m, in, tf_);
    const bool current_limited = bound_uq_for_current(uq_window, uq_bounded);
    VoltageCommand<T> cmd = current_safe_command(u1, uq_bounded, uq_window, in.u_limit_V);
    uq_error_.applied(cmd.uq_V);
    cmd.demand_V = sqrt_of(u1 * u1 + u2 * u2);
    const bool limited = cmd.limited || current_limited;
    // the v the limited voltage realises on the nominal model
    v1 += fl.G11 * (cmd.ud_V - u1);
    v2 += fl.G22 * (cmd.uq_V - u2);

    if (!limited) {
      int1_ += tf_ * em1;
      int2_ += tf_ * em2;
      adapt(0, phi1, g_.layer1_A, g_.k_eps1, g_.k_gam1, g_.eps1_max, g_.gam1_max);
      adapt(1, phi2, g_.layer2_rad_s2, g_.k_eps2, g_.k_gam2, g_.eps2_max, g_.gam2_max);
    }

    // exact integration of the reference model over one fast period
    ym1_ += tf_ * v1;
    ym2_ += tf_ * ym3_ + T(0.5) * tf_ * tf_ * v2;
    ym3_ += tf_ * v2;
    // At the current limit the machine's own acceleration is the most the
    // model may have: with a weaker magnet than the model's, the nominal
    // model would otherwise accelerate ahead at the same current.
    if (current_limited && sign_of(ym3_ - in.mech.accel_rad_s2) == sign_of(uq_bounded - u2)) {
      ym3_ = in.mech.accel_rad_s2;
    }
    // The model may not run away from a machine that cannot follow it (a
    // weaker magnet than the model's at the current limit): its speed is kept
    // within em2_max of the machine's, so the catch-up cannot overshoot.
    const T gap = ym2_ - in.mech.omega_rad_s;
    if (abs_of(gap) > g_.em2_max_rad_s) {
      ym2_ = in.mech.omega_rad_s + sign_of(gap) * g_.em2_max_rad_s;
      if (sign_of(ym3_ - in.mech.accel_rad_s2) == sign_of(gap)) ym3_ = in.mech.accel_rad_s2;
    }
    v_sum_[0] += v1;
    v_sum_[1] += v2;
    last_v_[0] = v1;
    last_v_[1] = v2;
    return cmd;
  }

  PasmcTelemetry<T> telemetry() const {
    return {ym1_, ym2_, ym3_, last_v_[0], last_v_[1], s_[0], s_[1], eps_[0], eps_[1], gam_[0], gam_[1]};
  }

 private:
  // v2 such that the model's acceleration stays within [lo, hi] after this step.
  T accel_bounded_rate(T v2, T lo, T hi) const {
    const T next = ym3_ + tf_ * v2;
    if (next > hi) return (hi - ym3_) / tf_;
    if (next < lo) return (lo - ym3_) / tf_;
    return v2;
  }

  void adapt(int i, T phi, T layer, T k_eps, T k_gam, T eps_max, T gam_max) {
    const T s_abs = abs_of(s_[i]);
    if (s_abs <= layer) return;  // dead zone: inside the layer the linear terms do the work
    eps_[i] = clamp(eps_[i] + tf_ * k_eps * s_abs, T(0), eps_max);
    gam_[i] = clamp(gam_[i] + tf_ * k_gam * s_abs * abs_of(phi), T(0), gam_max);
  }

  MotorModel<T> motor_{};
  PreviewGains<T> pg_{};
  PasmcGains<T> g_{};
  T tf_{};
  T inv_n_{};
  T ym1_{}, ym2_{}, ym3_{};
  T z_prev_[3]{};
  T v_[2]{};
  T v_sum_[2]{};
  T last_v_[2]{};
  T int1_{}, int2_{};
  T s_[2]{};
  T eps_[2]{}, gam_[2]{};
  UqModelError<T> uq_error_{};  // the current bound's measured model error
};

}  // namespace fuelpump::core
