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
// the window of q voltages for which the nominal model's one-step prediction
// of iq stays within +-iq_limit.
template <typename T>
struct UqWindow {
  T lo_V;
  T hi_V;
};

template <typename T>
constexpr UqWindow<T> uq_window_for_current(const MotorModel<T>& m, const FastInputs<T>& in, T period_s) {
  const T we = m.pole_pairs * in.mech.omega_rad_s;
  const T back_emf = m.R_ohm * in.iq_A + we * (m.L_H * in.id_A + m.psi_Wb);
  const T k = m.L_H / period_s;
  return UqWindow<T>{back_emf + k * (-in.iq_limit_A - in.iq_A), back_emf + k * (in.iq_limit_A - in.iq_A)};
}

// The measured error of that prediction, and the window that allows for it.
// The nominal window trusts the model; with a plant unlike it (Case 2.2: flux
// 0.02 Wb against the model's 0.05 Wb, 38 V of back EMF at top speed that is not
// there) iq moves 1.6 A per period further than predicted, twice over (the
// drive's PWM-delay prediction and the window's own step), and passes the limit.
// So each step compares the iq the controller gets now with the one the last
// step predicted for now from the voltage it actually commanded; the residual,
// as volts of q voltage (L/Tf times the amps), is the model error of one period.
// Its low-pass (kGain per period: a time constant of about 4 periods, 0.2 ms at
// 20 kHz) estimates it signed: the error of a wrong flux, resistance or dead time
// moves with speed and current, slowly against the period, and zero-mean sensor
// noise and PWM ripple average out; a wrong inductance gives an error in
// proportion to each step's current change, which it follows only in part (the
// 0.3 A that Case 2.2's PASMC still passes 60 A by, tests/sim/test_current_limit.cpp).
// The residual is bounded by kErrorMax_V. The window is then the nominal one
// shifted by kHorizon times the estimate (S), intersected with the nominal one (N): the measurement
// only ever narrows the window on the side it says is short, so where the model
// is right (Case 1, Case 3, the five-phase runs) the window stays the model's,
// and a wrong or spurious residual never widens it. Only if N and S do not meet
// (|kHorizon e| beyond the window's width 2 L/Tf iq_limit) is S taken whole.
template <typename T>
class UqModelError {
 public:
  static constexpr T kGain = T(0.25);         // 2^-2 per period (FixedUqModelError: a shift)
  static constexpr T kHorizon = T(2);         // periods the bound looks through: delay prediction + own step
  static constexpr T kErrorMax_V = T(100);    // largest residual taken (a wrong psi of 0.035 Wb at 700 rad/s)

  void reset() {
    primed_ = false;
    error_V_ = T(0);
  }

  // The window for this step (call once per step, then applied()).
  UqWindow<T> window(const MotorModel<T>& m, const FastInputs<T>& in, T period_s) {
    const T we = m.pole_pairs * in.mech.omega_rad_s;
    const T k = m.L_H / period_s;
    const T k_iq = k * in.iq_A;
    // uq - center is L/Tf times the iq one step on (the prediction)
    center_V_ = m.R_ohm * in.iq_A + we * (m.L_H * in.id_A + m.psi_Wb) - k_iq;
    if (primed_) {
      const T residual = clamp(k_iq - predicted_V_, -kErrorMax_V, kErrorMax_V);
      error_V_ += kGain * (residual - error_V_);
    }
    const T half = k * in.iq_limit_A;
    const T shift = kHorizon * error_V_;
    const UqWindow<T> n{center_V_ - half, center_V_ + half};
    const UqWindow<T> s{n.lo_V - shift, n.hi_V - shift};
    const UqWindow<T> both{s.lo_V > n.lo_V ? s.lo_V : n.lo_V, s.hi_V < n.hi_V ? s.hi_V : n.hi_V};
    return both.lo_V <= both.hi_V ? both : s;
  }

  // The q voltage the step commanded (after every limit): the prediction for the next step.
  void applied(T uq_V) {
    predicted_V_ = uq_V - center_V_;
    primed_ = true;
  }

  T error_V() const { return error_V_; }  // the estimate, volts of q voltage per period

 private:
  T center_V_{};
  T predicted_V_{};
  T error_V_{};
  bool primed_ = false;
};

// The q voltage bounded to that window. Returns true when the bound acted.
template <typename T>
constexpr bool bound_uq_for_current(const UqWindow<T>& w, T& uq_V) {
  const T bounded = clamp(uq_V, w.lo_V, w.hi_V);
  const bool acted = bounded != uq_V;
  uq_V = bounded;
  return acted;
}

// The circle limit for a command whose uq was bounded to the current window:
// d-axis priority (limit_dq) as long as the uq it leaves is still inside the
// window; where it is not (a large d demand at high speed, e.g. the cross
// coupling of a braking current, would take the q voltage that holds the back
// EMF), the q axis gets the voltage the current bound needs (within the
// circle) and d the rest. Without this, a hard deceleration at high speed
// lets the back EMF drive iq far past the limit (an overcurrent trip).
template <typename T>
constexpr VoltageCommand<T> current_safe_command(T ud_V, T uq_V, const UqWindow<T>& w, T vmax_V) {
  VoltageCommand<T> c = limited_command(ud_V, uq_V, vmax_V);
  if (c.limited && (c.uq_V < w.lo_V || c.uq_V > w.hi_V)) {
    const T uq_need = clamp(c.uq_V < w.lo_V ? w.lo_V : w.hi_V, -vmax_V, vmax_V);
    const T room = vmax_V * vmax_V - uq_need * uq_need;
    const T ud_max = room > T(0) ? sqrt_of(room) : T(0);
    c.uq_V = uq_need;
    c.ud_V = clamp(ud_V, -ud_max, ud_max);
  }
  return c;
}

}  // namespace fuelpump::core
