#pragma once
// The drive: one time base, current loop every PWM period, speed/preview loop
// every N periods (at the tail of the N-th period, after the fast step, so it
// never delays the duties). Fixed work per step, no heap, no OS, no libm.
//
//   sensors -> VSD/Park -> observer -> [slow: reference, field weakening,
//   speed/preview loop] -> current loop (PI | SMC | PASMC) -> x-y PI ->
//   inverse Park -> SVPWM duties
#include <cstddef>
#include <cstdint>

#include "fuelpump/core/field_weakening.hpp"
#include "fuelpump/core/five_phase.hpp"
#include "fuelpump/core/pasmc.hpp"
#include "fuelpump/core/pi.hpp"
#include "fuelpump/core/reference.hpp"
#include "fuelpump/core/smc.hpp"
#include "fuelpump/core/vsd.hpp"

namespace fuelpump::core {

enum class ControllerKind : std::uint8_t { kPi = 0, kSmc = 1, kPasmc = 2 };

template <typename T>
struct XyGains {
  T kp_V_A = T(0.25e-3 * 2000.0);  // Lz * 2000 rad/s
  T ki_V_As = T(0.5 * 2000.0);     // R * 2000 rad/s
};

template <typename T>
struct DriveConfig {
  ControllerKind controller = ControllerKind::kPasmc;
  MotorModel<T> motor{};
  PumpModel<T> pump{};
  DriveLimits<T> limits{};
  T pwm_period_s = T(50e-6);             // 20 kHz
  std::uint32_t slow_divider = 10;       // 2 kHz speed/preview loop
  T shaping_time_constant_s = T(0.01);   // section 3
  T observer_bandwidth_hz = T(200);
  T reference_lead_s = T(2.5e-3);        // delivery-path lag: flowmeter 1 ms + outlet line + servo, see README
  // The duties computed from the sample of period k take effect in period k+1
  // (the MCU's PWM shadow registers; the plant's inverter.pwm_update_delay_periods).
  // true: the current loop works on the state predicted for the start of period
  // k+1 and the inverse Park uses the angle 1.5 periods ahead; false: the
  // measured state and 0.5 periods (right only for a plant without the delay).
  bool compensate_pwm_delay = true;
  PreviewGains<T> preview{};             // PASMC slow loop; preview_steps also sets the window
  PasmcGains<T> pasmc{};
  SmcGains<T> smc{};
  PiGains<T> pi{};
  XyGains<T> xy{};
  typename FieldWeakening<T>::Gains fw{};
  constexpr T slow_period_s() const { return pwm_period_s * static_cast<T>(slow_divider); }
};

template <typename T>
struct SensorInputs {
  T i_phase_A[kPhases];
  T theta_m_rad;
  T vdc_V;
  T flowmeter_m3_s;
};

template <typename T>
struct DriveCommand {
  T flow_at_horizon_m3_s;   // demanded flow at t + l_y (read on slow ticks)
  bool enable;
};

template <typename T>
struct DriveTelemetry {
  T id_A, iq_A, ix_A, iy_A;
  T omega_rad_s, accel_rad_s2, load_torque_Nm;
  T id_ref_A, omega_ref_rad_s, shaped_flow_m3_s;
  T ud_V, uq_V, ux_V, uy_V;
  T u_demand_V, u_limit_V;
  bool voltage_limited;
  bool duty_clamped;
  bool slow_tick;
};

template <typename T>
struct DriveOutput {
  T duty[kPhases];
  bool enable;
};

template <typename T>
class Drive {
 public:
  void configure(const DriveConfig<T>& c) {
    cfg_ = c;
    const T ts = c.slow_period_s();
    map_ = FlowToSpeed<T>(c.pump);
    const T shaping_pole = exp_of(-ts / c.shaping_time_constant_s);
    const std::size_t lead = static_cast<std::size_t>(round_to_int(c.reference_lead_s / ts));
    const std::size_t m = c.controller == ControllerKind::kPasmc ? c.preview.preview_steps : 0;
    ref_.configure(m, lead, shaping_pole, ts, map_, c.preview.preview_steps);
    observer_.configure(exp_of(-Const<T>::two_pi * c.observer_bandwidth_hz * c.pwm_period_s), c.pwm_period_s);
    pasmc_.configure(c.motor, c.preview, c.pasmc, c.pwm_period_s, c.slow_divider);
    smc_.configure(c.motor, c.smc, c.pwm_period_s);
    pi_.configure(c.pi, c.pwm_period_s, ts);
    open_phase_ = -1;
  }

  // Post-fault operation on five phases (five_phase.hpp): phase 0..5 (a1 b1 c1
  // a2 b2 c2) open, or -1 for the healthy six-phase drive.
  void set_open_phase(int phase) {
    open_phase_ = (phase >= 0 && phase < kPhases) ? phase : -1;
    if (open_phase_ >= 0) five_.configure(open_phase_);
  }
  int open_phase() const { return open_phase_; }

  // Start as if the drive had been running in steady state at the commanded
  // flow: from the first sensor sample alone (the measured currents and angle,
  // the load taken as what holds the speed), so the firmware starts the same
  // way in one process, over the bus and on the MCU.
  void reset_steady(T flow_m3_s, const SensorInputs<T>& s) {
    const MotorModel<T>& m = cfg_.motor;
    ref_.reset(flow_m3_s);
    const T omega = map_.speed_rad_s(flow_m3_s);
    const Vsd<T> iv = vsd_from_phases(s.i_phase_A);
    const Dq<T> idq = park(iv.alpha, iv.beta, sin_cos(wrap_two_pi(m.pole_pairs * s.theta_m_rad)));
    const T load_Nm = m.torque_constant_Nm_A() * idq.q - m.B_Nms * omega;
    observer_.reset(s.theta_m_rad, omega, -load_Nm / m.J_kgm2);
    fw_.reset();
    const T vlim = s.vdc_V * Const<T>::inv_sqrt3 * cfg_.limits.modulation_margin;
    id_ref_ = fw_.update(m, cfg_.limits, cfg_.fw, omega, idq.q, T(0), vlim, T(0));
    const T we = m.pole_pairs * omega;
    const T ud0 = m.R_ohm * id_ref_ - we * m.L_H * idq.q;
    const T uq0 = m.R_ohm * idq.q + we * m.L_H * id_ref_ + we * m.psi_Wb;
    pasmc_.reset(id_ref_, omega, T(0));
    smc_.reset();
    pi_.reset(idq.q, ud0, uq0);
    u_prev_[0] = ud0;  // the plant's first period applies the first command: about this
    u_prev_[1] = uq0;
    xy_int_[0] = xy_int_[1] = T(0);
    u_demand_sum_ = T(0);
    iq_sum_ = T(0);
    tick_in_period_ = 0;
    ref_.window(window_);
  }

  void step(const SensorInputs<T>& s, const DriveCommand<T>& cmd, DriveOutput<T>& out) {
    const MotorModel<T>& m = cfg_.motor;
    const DriveLimits<T>& lim = cfg_.limits;
    // measurements
    const Vsd<T> iv = vsd_from_phases(s.i_phase_A);
    const T theta_e = wrap_two_pi(m.pole_pairs * s.theta_m_rad);
    const SinCos<T> sc = sin_cos(theta_e);
    const Dq<T> idq = park(iv.alpha, iv.beta, sc);
    const T kt = m.torque_constant_Nm_A();
    const T known_accel = (kt * idq.q - m.B_Nms * observer_.estimate(T(0), m).omega_rad_s) / m.J_kgm2;
    const MechanicalEstimate<T> mech = observer_.update(s.theta_m_rad, known_accel, m);

    const T vlim_set = s.vdc_V * Const<T>::inv_sqrt3 * lim.modulation_margin;
    T ux = T(0);
    T uy = T(0);
    T u_xy = T(0);
    T current_max_A = lim.current_max_A;
    if (open_phase_ < 0) {
      // x-y currents to zero (stationary frame PI, own voltage budget)
      ux = cfg_.xy.kp_V_A * (-iv.x) + xy_int_[0];
      uy = cfg_.xy.kp_V_A * (-iv.y) + xy_int_[1];
      const T xy_ok_x = clamp(ux, -lim.xy_voltage_max_V, lim.xy_voltage_max_V);
      const T xy_ok_y = clamp(uy, -lim.xy_voltage_max_V, lim.xy_voltage_max_V);
      if (xy_ok_x == ux) xy_int_[0] += cfg_.xy.ki_V_As * cfg_.pwm_period_s * (-iv.x);
      if (xy_ok_y == uy) xy_int_[1] += cfg_.xy.ki_V_As * cfg_.pwm_period_s * (-iv.y);
      ux = xy_ok_x;
      uy = xy_ok_y;
      u_xy = sqrt_of(ux * ux + uy * uy);
    } else {
      // five phases: x-y set after the d-q voltage is known (below); the peak phase current is larger
      u_xy = five_.budget_V();
      current_max_A = lim.current_max_A * kFivePhaseCurrentShare<T>;
    }

    FastInputs<T> in{};
    in.id_A = idq.d;
    in.iq_A = idq.q;
    in.mech = mech;
    if (cfg_.compensate_pwm_delay) {
      // The voltage computed now acts over [t_k+1, t_k+2]; over [t_k, t_k+1] the one
      // computed at k-1 (u_prev_) is already in flight. So the control law gets the
      // state at t_k+1 predicted from that voltage (Smith-predictor style, one step
      // of the nominal Eq.(1) and of Eq.(2)) and, with its time relabelled one step
      // ahead, stays what it was for a prompt inverter: its own one-step predictions
      // (Eq.(19) feedback linearisation, the current bound) then reach t_k+2.
      const T k_L = cfg_.pwm_period_s / m.L_H;
      const T we = m.pole_pairs * mech.omega_rad_s;
      in.id_A = idq.d + k_L * (u_prev_[0] - m.R_ohm * idq.d + we * m.L_H * idq.q);
      in.iq_A = idq.q + k_L * (u_prev_[1] - m.R_ohm * idq.q - we * (m.L_H * idq.d + m.psi_Wb));
      // the load (what the observer estimates) held over the period
      const T accel_next = mech.accel_rad_s2 + kt * (in.iq_A - idq.q) / m.J_kgm2;
      in.mech.omega_rad_s = mech.omega_rad_s + T(0.5) * cfg_.pwm_period_s * (mech.accel_rad_s2 + accel_next);
      in.mech.accel_rad_s2 = accel_next;
    }
    in.u_limit_V = vlim_set - u_xy;
    const T iq_room = current_max_A * current_max_A - in.id_A * in.id_A;
    in.iq_limit_A = iq_room > T(0) ? sqrt_of(iq_room) : T(0);

    VoltageCommand<T> u{};
    switch (cfg_.controller) {
      case ControllerKind::kPasmc:
        u = pasmc_.fast_step(in);
        break;
      case ControllerKind::kSmc: {
        SmcReference<T> r{id_ref_, T(0), window_.omega_rad_s[0], window_.omega_dot_rad_s2,
                          window_.omega_ddot_rad_s3};
        u = smc_.fast_step(in, r);
        break;
      }
      case ControllerKind::kPi:
      default:
        u = pi_.fast_step(in, id_ref_, s.vdc_V);
        break;
    }
    if (!cmd.enable) {
      u = VoltageCommand<T>{T(0), T(0), T(0), false};
    }

    u_prev_[0] = u.ud_V;  // in flight over the next period
    u_prev_[1] = u.uq_V;

    // Inverse Park at the middle of the period the duties will be applied in:
    // sampled at t_k, applied over [t_k+1, t_k+2] with the delay (1.5 periods
    // ahead), over [t_k, t_k+1] without (0.5 periods ahead).
    const T periods_ahead = cfg_.compensate_pwm_delay ? T(1.5) : T(0.5);
    const T theta_apply =
        wrap_two_pi(theta_e + periods_ahead * m.pole_pairs * mech.omega_rad_s * cfg_.pwm_period_s);
    const SinCos<T> sca = sin_cos(theta_apply);
    Vsd<T> uv{T(0), T(0), ux, uy};
    inverse_park(Dq<T>{u.ud_V, u.uq_V}, sca, uv.alpha, uv.beta);
    if (open_phase_ >= 0) {
      five_.voltages(iv, uv.alpha, uv.beta, m.pole_pairs * mech.omega_rad_s, sca, m, cfg_.xy.kp_V_A,
                     cfg_.xy.ki_V_As, lim.xy_voltage_max_V, cfg_.pwm_period_s, uv.x, uv.y);
      if (!cmd.enable) uv.x = uv.y = T(0);
      ux = uv.x;
      uy = uv.y;
    }
    T v_phase[kPhases];
    phases_from_vsd(uv, v_phase);
    const bool clamped = svpwm_duties(v_phase, s.vdc_V, out.duty);
    out.enable = cmd.enable;

    // slow-loop bookkeeping
    u_demand_sum_ += u.demand_V;
    iq_sum_ += idq.q;
    // the position in the slow period as a counter that restarts with it: no division per step,
    // and no phase jump where a free-running count would wrap (2^32 periods, 60 h at 20 kHz,
    // where 2^32 is not a multiple of the divider); the application counts the same way
    const bool slow_tick = tick_in_period_ == cfg_.slow_divider - 1U;
    if (slow_tick) {
      slow_step(mech, cmd, in.iq_limit_A, vlim_set);
    }
    tick_in_period_ = tick_in_period_ + 1U >= cfg_.slow_divider ? 0U : tick_in_period_ + 1U;

    tel_ = DriveTelemetry<T>{idq.d, idq.q, iv.x, iv.y, mech.omega_rad_s, mech.accel_rad_s2, mech.load_torque_Nm,
                             id_ref_, window_.omega_rad_s[0], window_.shaped_now_m3_s, u.ud_V, u.uq_V, ux, uy,
                             u.demand_V, in.u_limit_V, u.limited, clamped, slow_tick};
  }

  const DriveTelemetry<T>& telemetry() const { return tel_; }
  PasmcTelemetry<T> pasmc_telemetry() const { return pasmc_.telemetry(); }
  const DriveConfig<T>& config() const { return cfg_; }
  std::size_t preview_steps() const { return ref_.preview_steps(); }

 private:
  void slow_step(const MechanicalEstimate<T>& mech, const DriveCommand<T>& cmd, T iq_limit_A, T vlim_V) {
    const T inv_n = T(1) / static_cast<T>(cfg_.slow_divider);
    const T ts = cfg_.slow_period_s();
    ref_.push(cmd.flow_at_horizon_m3_s);
    ref_.window(window_);
    id_ref_ = fw_.update(cfg_.motor, cfg_.limits, cfg_.fw, mech.omega_rad_s, iq_sum_ * inv_n, u_demand_sum_ * inv_n,
                         vlim_V, ts);
    u_demand_sum_ = T(0);
    iq_sum_ = T(0);
    switch (cfg_.controller) {
      case ControllerKind::kPasmc:
        pasmc_.slow_step(window_, id_ref_);
        break;
      case ControllerKind::kPi:
        pi_.slow_step(window_.omega_rad_s[0], mech.omega_rad_s, iq_limit_A);
        break;
      case ControllerKind::kSmc:
      default:
        break;  // SMC runs entirely in the fast loop
    }
  }

  DriveConfig<T> cfg_{};
  FlowToSpeed<T> map_{};
  FlowReference<T> ref_{};
  ReferenceWindow<T> window_{};
  SpeedObserver<T> observer_{};
  FieldWeakening<T> fw_{};
  Pasmc<T> pasmc_{};
  Smc<T> smc_{};
  CascadedPi<T> pi_{};
  T xy_int_[2]{};
  FivePhaseXy<T> five_{};
  int open_phase_ = -1;  // -1: six phases
  T u_prev_[2]{};  // d-q voltage computed one step ago: the one applied in this period
  T id_ref_{};
  T u_demand_sum_{};
  T iq_sum_{};
  std::uint32_t tick_in_period_ = 0;  // steps since the last slow tick
  DriveTelemetry<T> tel_{};
};

}  // namespace fuelpump::core
