#include "pil_drive_kernel.hpp"

#include "fuelpump/core/drive.hpp"
#include "fuelpump/pil/kernel.hpp"
#include "fuelpump_preview_gains_default.hpp"

#ifndef FUELPUMP_PIL_CONTROLLER
#error "FUELPUMP_PIL_CONTROLLER must be 0 (pi), 1 (smc) or 2 (pasmc)"
#endif

namespace fuelpump::pil::drive {
namespace {

namespace fc = fuelpump::core;

class DriveKernel final : public TypedPilKernel<DriveKernel, DriveInput, DriveOutput> {
 public:
  void reset() override {
    fc::DriveConfig<float> cfg{};
    cfg.controller = static_cast<fc::ControllerKind>(FUELPUMP_PIL_CONTROLLER);
    cfg.preview = fc::generated::kPreviewGainsDefault;
    drive_.configure(cfg);
    started_ = false;
  }

  void step_typed(const DriveInput& in, DriveOutput& out) {
    fc::SensorInputs<float> s{};
    for (int i = 0; i < fc::kPhases; ++i) s.i_phase_A[i] = in.i_phase_A[i];
    s.theta_m_rad = in.theta_m_rad;
    s.vdc_V = in.vdc_V;
    s.flowmeter_m3_s = in.flowmeter_m3_s;
    if (!started_) {  // first record: the steady start, as fuelpump-sim does it
      drive_.reset_steady(in.start_flow_m3_s, s);
      started_ = true;
    }
    const fc::DriveCommand<float> cmd{in.flow_at_horizon_m3_s, in.enable != 0U};
    fc::DriveOutput<float> o{};
    drive_.step(s, cmd, o);
    // The duties are the drive's output (the PWM compare values): written in the step.
    for (int i = 0; i < fc::kPhases; ++i) out.duty[i] = o.duty[i];
    enabled_ = o.enable;
  }

  // Outside the measured window (kernel.hpp), as in drive_fixed: the telemetry exists for
  // the comparison only, and the step does not read it back.
  void record_typed(DriveOutput& out) const {
    const fc::DriveTelemetry<float>& t = drive_.telemetry();
    out.ud_V = t.ud_V;
    out.uq_V = t.uq_V;
    out.u_demand_V = t.u_demand_V;
    out.id_ref_A = t.id_ref_A;
    out.omega_est_rad_s = t.omega_rad_s;
    out.accel_est_rad_s2 = t.accel_rad_s2;
    out.flags = drive_flags(t, enabled_);
  }

 private:
  fc::Drive<float> drive_{};
  bool started_ = false;
  bool enabled_ = false;
};

DriveKernel g_kernel;

}  // namespace
}  // namespace fuelpump::pil::drive

namespace fuelpump::pil {
PilKernel& pil_kernel() { return drive::g_kernel; }
}  // namespace fuelpump::pil
