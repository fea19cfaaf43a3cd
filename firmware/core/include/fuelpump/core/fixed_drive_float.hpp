#pragma once
// The float boundary of the fixed-point drive (fixed_drive.hpp), for the host
// tools and the application: float SensorInputs in, float DriveOutput and
// DriveTelemetry out, the interface of Drive<float>. Every conversion is here
// (fixed_float.hpp: round to nearest, saturate and count, NaN -> 0 and count);
// the step between them is FixedDrive::step, integer only. On a soft-float
// target these conversions are library calls: an MCU image feeds FixedDrive
// with its ADC's integers instead.
#include "fuelpump/core/drive.hpp"
#include "fuelpump/core/fixed_drive.hpp"

namespace fuelpump::core::fixed {

class FixedDriveFloat {
 public:
  void configure(const DriveConfig<float>& c) {
    boundary_.reset();
    d_.configure(c);
    tel_stale_ = true;
  }
  void reset_steady(float flow_m3_s, const SensorInputs<float>& s) {
    d_.reset_steady(from_float<40>(flow_m3_s, boundary_), to_fixed(s));
    tel_stale_ = true;
  }
  void step(const SensorInputs<float>& s, const DriveCommand<float>& cmd, DriveOutput<float>& out) {
    const FixedDriveCommand fc{from_float<40>(cmd.flow_at_horizon_m3_s, boundary_), cmd.enable};
    FixedDriveOutput fo{};
    d_.step(to_fixed(s), fc, fo);
    for (int k = 0; k < kPhases; ++k) out.duty[k] = to_float(fo.duty[k]);
    out.enable = fo.enable;
    tel_stale_ = true;
  }

  // Converted when read, from the fixed drive's telemetry of the last step (which only
  // configure, reset_steady and step change).
  const DriveTelemetry<float>& telemetry() const {
    if (tel_stale_) convert_telemetry();
    return tel_;
  }
  PasmcTelemetry<float> pasmc_telemetry() const {
    const FixedPasmcTelemetry p = d_.pasmc_telemetry();
    return {to_float(p.ym_id_A), to_float(p.ym_omega_rad_s), to_float(p.ym_accel_rad_s2), to_float(p.v1),
            to_float(p.v2),      to_float(p.s1),             to_float(p.s2),              to_float(p.eps1),
            to_float(p.eps2),    to_float(p.gam1),           to_float(p.gam2)};
  }
  const DriveConfig<float>& config() const { return d_.config(); }
  std::size_t preview_steps() const { return d_.preview_steps(); }
  const FixedDrive& fixed() const { return d_; }
  // Conversion events at this boundary (NaN or out-of-range inputs).
  const SatCounter& boundary_counter() const { return boundary_; }

  // The float sample as the fixed drive sees it: currents Q24, angle as a binary
  // angle (from Q27 radians, |theta| < 16 rad), Vdc Q20, flow Q40.
  FixedSensorInputs to_fixed(const SensorInputs<float>& s) {
    FixedSensorInputs f{};
    for (int k = 0; k < kPhases; ++k) f.i_phase_A[k] = from_float<24>(s.i_phase_A[k], boundary_);
    f.theta_m = angle_from_radians(from_float<27>(s.theta_m_rad, boundary_));
    f.vdc_V = from_float<20>(s.vdc_V, boundary_);
    f.flowmeter_m3_s = from_float<40>(s.flowmeter_m3_s, boundary_);
    return f;
  }

 private:
  void convert_telemetry() const {
    const FixedDriveTelemetry& t = d_.telemetry();
    tel_ = DriveTelemetry<float>{to_float(t.id_A),         to_float(t.iq_A),          to_float(t.ix_A),
                                 to_float(t.iy_A),         to_float(t.omega_rad_s),   to_float(t.accel_rad_s2),
                                 to_float(t.load_torque_Nm), to_float(t.id_ref_A),     to_float(t.omega_ref_rad_s),
                                 to_float(t.shaped_flow_m3_s), to_float(t.ud_V),      to_float(t.uq_V),
                                 to_float(t.ux_V),         to_float(t.uy_V),          to_float(t.u_demand_V),
                                 to_float(t.u_limit_V),    t.voltage_limited,         t.duty_clamped,
                                 t.slow_tick};
    tel_stale_ = false;
  }
  FixedDrive d_{};
  SatCounter boundary_{};
  mutable DriveTelemetry<float> tel_{};  // the fixed drive's, converted when read
  mutable bool tel_stale_ = true;
};

}  // namespace fuelpump::core::fixed
