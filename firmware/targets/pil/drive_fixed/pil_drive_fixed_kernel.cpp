#include "pil_drive_fixed_kernel.hpp"

#include "fuelpump/core/fixed_drive.hpp"
#include "fuelpump/pil/kernel.hpp"
#include "fuelpump_preview_gains_default.hpp"

#ifndef FUELPUMP_PIL_CONTROLLER
#error "FUELPUMP_PIL_CONTROLLER must be 0 (pi), 1 (smc) or 2 (pasmc)"
#endif

namespace fuelpump::pil::drive_fixed {
namespace {

namespace fc = fuelpump::core;
namespace fx = fuelpump::core::fixed;

class DriveFixedKernel final : public TypedPilKernel<DriveFixedKernel, DriveFixedInput, DriveFixedOutput> {
 public:
  // Configuration converts the float design to the Q formats (double arithmetic, once):
  // not part of the step.
  void reset() override {
    fc::DriveConfig<float> cfg{};
    cfg.controller = static_cast<fc::ControllerKind>(FUELPUMP_PIL_CONTROLLER);
    cfg.preview = fc::generated::kPreviewGainsDefault;
    drive_.configure(cfg);
    started_ = false;
  }

  void step_typed(const DriveFixedInput& in, DriveFixedOutput& out) {
    fx::FixedSensorInputs s{};
    for (int i = 0; i < fc::kPhases; ++i) s.i_phase_A[i] = fx::Amp::from_raw(in.i_phase_q24[i]);
    s.theta_m = fx::Angle{in.theta_m_turns};
    s.vdc_V = fx::Volt::from_raw(in.vdc_q20);
    s.flowmeter_m3_s = fx::Flow::from_raw(in.flowmeter_q40);
    if (!started_) {  // first record: the steady start, as fuelpump-sim does it
      drive_.reset_steady(fx::Flow::from_raw(in.start_flow_q40), s);
      started_ = true;
    }
    const fx::FixedDriveCommand cmd{fx::Flow::from_raw(in.flow_at_horizon_q40), in.enable != 0U};
    fx::FixedDriveOutput o{};
    drive_.step(s, cmd, o);
    // The duties are the drive's output (the PWM compare values): written in the step.
    for (int i = 0; i < fc::kPhases; ++i) out.duty_q30[i] = o.duty[i].raw();
    enabled_ = o.enable;
  }

  // Outside the measured window (kernel.hpp): telemetry and the nine stages' counter sum
  // exist for the comparison only, and the step does not read them back.
  void record_typed(DriveFixedOutput& out) const {
    const fx::FixedDriveTelemetry& t = drive_.telemetry();
    out.ud_q20 = t.ud_V.raw();
    out.uq_q20 = t.uq_V.raw();
    out.u_demand_q20 = t.u_demand_V.raw();
    out.id_ref_q24 = t.id_ref_A.raw();
    out.omega_est_q20 = t.omega_rad_s.raw();
    out.accel_est_q15 = t.accel_rad_s2.raw();
    out.flags = drive_flags(t, enabled_);
    const std::uint64_t events = drive_.counters().total();
    out.arithmetic_events = events > 0xFFFFFFFFU ? 0xFFFFFFFFU : static_cast<std::uint32_t>(events);
  }

 private:
  fx::FixedDrive drive_{};
  bool started_ = false;
  bool enabled_ = false;
};

DriveFixedKernel g_kernel;

}  // namespace
}  // namespace fuelpump::pil::drive_fixed

namespace fuelpump::pil {
PilKernel& pil_kernel() { return drive_fixed::g_kernel; }
}  // namespace fuelpump::pil
