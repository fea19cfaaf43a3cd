#pragma once
// Rotor angle tracking observer with load-acceleration estimate (alpha-beta-gamma
// form). States: angle, speed and the unknown part of the acceleration d
// (d = -TL/J plus every model error); the known part (Kt iq - B omega)/J comes
// from the nominal model. Three poles at exp(-2 pi f_obs Ts): f_obs sets how
// much of the gear-mesh torque ripple (z x shaft frequency) reaches the
// acceleration estimate, and so how much voltage the controllers spend on it.
#include "fuelpump/core/models.hpp"

namespace fuelpump::core {

template <typename T>
struct MechanicalEstimate {
  T theta_m_rad;      // [0, 2 pi)
  T omega_rad_s;
  T accel_rad_s2;     // total d(omega)/dt, load included
  T load_torque_Nm;   // -J d
};

template <typename T>
class SpeedObserver {
 public:
  // p = exp(-2 pi f Ts): the caller computes it (no exp in the core).
  void configure(T pole, T period_s) {
    const T one_m_p = T(1) - pole;
    const T a = T(1) - pole * pole * pole;
    const T b = T(1.5) * one_m_p * one_m_p * (T(1) + pole);
    const T g = T(0.5) * one_m_p * one_m_p * one_m_p;
    l_theta_ = a;
    l_omega_ = b / period_s;
    l_dist_ = T(2) * g / (period_s * period_s);
    ts_ = period_s;
  }

  void reset(T theta_m_rad, T omega_rad_s, T disturbance_rad_s2) {
    theta_ = wrap_two_pi(theta_m_rad);
    omega_ = omega_rad_s;
    dist_ = disturbance_rad_s2;
  }

  // known_accel_rad_s2 = (Kt iq - B omega)/J with the nominal model.
  MechanicalEstimate<T> update(T theta_meas_rad, T known_accel_rad_s2, const MotorModel<T>& m) {
    const T accel = known_accel_rad_s2 + dist_;
    const T theta_pred = theta_ + ts_ * omega_ + T(0.5) * ts_ * ts_ * accel;
    const T omega_pred = omega_ + ts_ * accel;
    const T err = wrap_pi(theta_meas_rad - theta_pred);
    theta_ = wrap_two_pi(theta_pred + l_theta_ * err);
    omega_ = omega_pred + l_omega_ * err;
    dist_ = dist_ + l_dist_ * err;
    return estimate(known_accel_rad_s2, m);
  }

  MechanicalEstimate<T> estimate(T known_accel_rad_s2, const MotorModel<T>& m) const {
    return {theta_, omega_, known_accel_rad_s2 + dist_, -m.J_kgm2 * dist_};
  }

  T gain_theta() const { return l_theta_; }
  T gain_omega() const { return l_omega_; }
  T gain_dist() const { return l_dist_; }

 private:
  T theta_{}, omega_{}, dist_{};
  T l_theta_{}, l_omega_{}, l_dist_{}, ts_{};
};

}  // namespace fuelpump::core
