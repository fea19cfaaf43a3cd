#pragma once
// The application's drive in the arithmetic the board asks for: the float32
// core (core::Drive<float>) or the fixed-point core (core::fixed::FixedDrive). One
// interface, the Drive<float> one; the choice is made at configure() and holds
// until the next configure().
//
// The fixed path is integer from the frame fields to the PWM command: the sample's
// float32 fields are taken as their bit patterns (the SensorFrame codec carries
// them bit for bit) and converted to FixedDrive's Q formats by integer operations
// (core/fixed_float_bits.hpp: currents Q24, angle as a binary angle from Q27
// radians, Vdc Q20, flows Q40), the duties back to float32 bit patterns the same
// way. Each conversion gives exactly what fixed_drive_float.hpp's double-based
// one gives, so the results are those of core::fixed::FixedDriveFloat bit for bit.
// The telemetry (DriveTelemetry<float>, PasmcTelemetry<float>) is converted only
// when read: telemetry() at the slow telemetry rate; omega_rad_s() and
// omega_ref_rad_s() convert one field for the application's per-period checks,
// u_demand_V(), u_limit_V() and voltage_limited() for the simulator's metrics.
#include <cstdint>

#include "fuelpump/core/drive.hpp"
#include "fuelpump/core/fixed/fixed_math.hpp"
#include "fuelpump/core/fixed_drive.hpp"
#include "fuelpump/core/fixed_float_bits.hpp"

namespace fuelpump::app {

enum class Arith : std::uint8_t { kFloat = 0, kFixed = 1 };

inline const char* arith_name(Arith a) { return a == Arith::kFixed ? "fixed" : "float"; }

class ArithDrive {
 public:
  // The fixed drive and its float boundary's counter, as FixedDriveFloat shows them.
  class FixedView {
   public:
    const core::fixed::FixedDrive& fixed() const { return d_; }
    // Conversion events at the boundary (NaN or out-of-range inputs).
    const core::fixed::SatCounter& boundary_counter() const { return c_; }

   private:
    friend class ArithDrive;
    FixedView(const core::fixed::FixedDrive& d, const core::fixed::SatCounter& c) : d_(d), c_(c) {}
    const core::fixed::FixedDrive& d_;
    const core::fixed::SatCounter& c_;
  };

  void configure(const core::DriveConfig<float>& c, Arith a) {
    arith_ = a;
    if (a == Arith::kFixed) {
      boundary_.reset();
      fixed_.configure(c);
      tel_stale_ = true;
    } else {
      float_.configure(c);
    }
  }
  void reset_steady(float flow_m3_s, const core::SensorInputs<float>& s) {
    if (arith_ == Arith::kFixed) {
      reset_steady_fixed(flow_m3_s, s);
    } else {
      float_.reset_steady(flow_m3_s, s);
    }
  }
  // The branches of reset_steady() and step() with Arith::kFixed, integer only (the
  // float fields are moved as bit patterns, never computed with).
  void reset_steady_fixed(float flow_m3_s, const core::SensorInputs<float>& s) {
    fixed_.reset_steady(core::fixed::from_float_bits<40>(core::fixed::float_bits(flow_m3_s), boundary_), to_fixed(s));
    tel_stale_ = true;
  }
  void step(const core::SensorInputs<float>& s, const core::DriveCommand<float>& cmd, core::DriveOutput<float>& out) {
    if (arith_ == Arith::kFixed) {
      step_fixed(s, cmd, out);
    } else {
      float_.step(s, cmd, out);
    }
  }
  void step_fixed(const core::SensorInputs<float>& s, const core::DriveCommand<float>& cmd,
                  core::DriveOutput<float>& out) {
    namespace fx = core::fixed;
    const fx::FixedDriveCommand fc{fx::from_float_bits<40>(fx::float_bits(cmd.flow_at_horizon_m3_s), boundary_),
                                   cmd.enable};
    fx::FixedDriveOutput fo{};
    fixed_.step(to_fixed(s), fc, fo);
    for (int k = 0; k < core::kPhases; ++k) out.duty[k] = fx::bits_float(fx::to_float_bits(fo.duty[k]));
    out.enable = fo.enable;
    tel_stale_ = true;
  }

  const core::DriveTelemetry<float>& telemetry() const {
    if (arith_ != Arith::kFixed) return float_.telemetry();
    if (tel_stale_) convert_telemetry();
    return tel_;
  }
  // One field of telemetry(), converted alone (the per-period checks of the application).
  float omega_rad_s() const {
    return arith_ == Arith::kFixed ? to_float(fixed_.telemetry().omega_rad_s) : float_.telemetry().omega_rad_s;
  }
  float omega_ref_rad_s() const {
    return arith_ == Arith::kFixed ? to_float(fixed_.telemetry().omega_ref_rad_s)
                                   : float_.telemetry().omega_ref_rad_s;
  }
  // The voltage fields of telemetry(), converted alone (the simulator's per-period metrics).
  float u_demand_V() const {
    return arith_ == Arith::kFixed ? to_float(fixed_.telemetry().u_demand_V) : float_.telemetry().u_demand_V;
  }
  float u_limit_V() const {
    return arith_ == Arith::kFixed ? to_float(fixed_.telemetry().u_limit_V) : float_.telemetry().u_limit_V;
  }
  bool voltage_limited() const {
    return arith_ == Arith::kFixed ? fixed_.telemetry().voltage_limited : float_.telemetry().voltage_limited;
  }
  core::PasmcTelemetry<float> pasmc_telemetry() const {
    if (arith_ != Arith::kFixed) return float_.pasmc_telemetry();
    const core::fixed::FixedPasmcTelemetry p = fixed_.pasmc_telemetry();
    return {to_float(p.ym_id_A), to_float(p.ym_omega_rad_s), to_float(p.ym_accel_rad_s2), to_float(p.v1),
            to_float(p.v2),      to_float(p.s1),             to_float(p.s2),              to_float(p.eps1),
            to_float(p.eps2),    to_float(p.gam1),           to_float(p.gam2)};
  }
  const core::DriveConfig<float>& config() const { return arith_ == Arith::kFixed ? fixed_.config() : float_.config(); }
  std::size_t preview_steps() const {
    return arith_ == Arith::kFixed ? fixed_.preview_steps() : float_.preview_steps();
  }
  // Five-phase post-fault mode after an open phase: core/five_phase.hpp (float) or
  // core/fixed_five_phase.hpp (fixed, integer-only step). Both cores ride through,
  // so this returns true; the bool stays for a core that could not.
  bool set_open_phase(int phase) {
    if (arith_ == Arith::kFixed) {
      fixed_.set_open_phase(phase);
    } else {
      float_.set_open_phase(phase);
    }
    return true;
  }
  int open_phase() const { return arith_ == Arith::kFixed ? fixed_.open_phase() : float_.open_phase(); }
  Arith arith() const { return arith_; }
  // The fixed drive (its per-stage saturation counters) and the boundary's counter;
  // meaningful with Arith::kFixed.
  FixedView fixed_drive() const { return FixedView(fixed_, boundary_); }

 private:
  template <int F>
  static float to_float(core::fixed::Fixed<F> x) {
    return core::fixed::bits_float(core::fixed::to_float_bits(x));
  }

  // The float sample as the fixed drive sees it: currents Q24, angle as a binary
  // angle (from Q27 radians, |theta| < 16 rad), Vdc Q20, flow Q40 (as FixedDriveFloat::to_fixed).
  core::fixed::FixedSensorInputs to_fixed(const core::SensorInputs<float>& s) {
    namespace fx = core::fixed;
    fx::FixedSensorInputs f{};
    for (int k = 0; k < core::kPhases; ++k) f.i_phase_A[k] = fx::from_float_bits<24>(fx::float_bits(s.i_phase_A[k]), boundary_);
    f.theta_m = fx::angle_from_radians(fx::from_float_bits<27>(fx::float_bits(s.theta_m_rad), boundary_));
    f.vdc_V = fx::from_float_bits<20>(fx::float_bits(s.vdc_V), boundary_);
    f.flowmeter_m3_s = fx::from_float_bits<40>(fx::float_bits(s.flowmeter_m3_s), boundary_);
    return f;
  }

  void convert_telemetry() const {
    const core::fixed::FixedDriveTelemetry& t = fixed_.telemetry();
    tel_ = core::DriveTelemetry<float>{to_float(t.id_A),         to_float(t.iq_A),          to_float(t.ix_A),
                                       to_float(t.iy_A),         to_float(t.omega_rad_s),   to_float(t.accel_rad_s2),
                                       to_float(t.load_torque_Nm), to_float(t.id_ref_A),     to_float(t.omega_ref_rad_s),
                                       to_float(t.shaped_flow_m3_s), to_float(t.ud_V),      to_float(t.uq_V),
                                       to_float(t.ux_V),         to_float(t.uy_V),          to_float(t.u_demand_V),
                                       to_float(t.u_limit_V),    t.voltage_limited,         t.duty_clamped,
                                       t.slow_tick};
    tel_stale_ = false;
  }

  Arith arith_ = Arith::kFloat;
  core::Drive<float> float_{};
  core::fixed::FixedDrive fixed_{};
  core::fixed::SatCounter boundary_{};
  mutable core::DriveTelemetry<float> tel_{};  // the fixed drive's, converted when read
  mutable bool tel_stale_ = true;
};

}  // namespace fuelpump::app
