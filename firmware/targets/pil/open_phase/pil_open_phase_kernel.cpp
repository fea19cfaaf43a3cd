#include "pil_open_phase_kernel.hpp"

#include "fuelpump/app/arith_drive.hpp"
#include "fuelpump/pil/kernel.hpp"
#include "fuelpump_preview_gains_default.hpp"

#ifndef FUELPUMP_PIL_CONTROLLER
#error "FUELPUMP_PIL_CONTROLLER must be 0 (pi), 1 (smc) or 2 (pasmc)"
#endif
#ifndef FUELPUMP_PIL_ARITH_FIXED
#error "FUELPUMP_PIL_ARITH_FIXED must be 0 (float) or 1 (fixed)"
#endif

namespace fuelpump::pil::open_phase {
namespace {

namespace fa = fuelpump::app;
namespace fc = fuelpump::core;
namespace fx = fuelpump::core::fixed;

constexpr bool kFixed = FUELPUMP_PIL_ARITH_FIXED != 0;

class OpenPhaseKernel final : public TypedPilKernel<OpenPhaseKernel, OpenPhaseInput, OpenPhaseOutput> {
 public:
  // Configuration (the fixed build: the float design to the Q formats, double
  // arithmetic, once) is not part of the step.
  void reset() override {
    fc::DriveConfig<float> cfg{};
    cfg.controller = static_cast<fc::ControllerKind>(FUELPUMP_PIL_CONTROLLER);
    cfg.preview = fc::generated::kPreviewGainsDefault;
    drive_.configure(cfg, kFixed ? fa::Arith::kFixed : fa::Arith::kFloat);
    started_ = false;
  }

  void step_typed(const OpenPhaseInput& in, OpenPhaseOutput& out) {
    fc::SensorInputs<float> s{};
    for (int i = 0; i < fc::kPhases; ++i) s.i_phase_A[i] = in.i_phase_A[i];
    s.theta_m_rad = in.theta_m_rad;
    s.vdc_V = in.vdc_V;
    s.flowmeter_m3_s = in.flowmeter_m3_s;
    if (!started_) {  // first record: the steady start, as fuelpump-sim does it
      if constexpr (kFixed) {
        drive_.reset_steady_fixed(in.start_flow_m3_s, s);
      } else {
        drive_.reset_steady(in.start_flow_m3_s, s);
      }
      started_ = true;
    }
    // FirmwareApp::fault_hook: the monitor's open phase into the drive, before its step
    if (in.open_phase != drive_.open_phase()) static_cast<void>(drive_.set_open_phase(in.open_phase));
    const fc::DriveCommand<float> cmd{in.flow_at_horizon_m3_s, in.enable != 0U};
    fc::DriveOutput<float> o{};
    if constexpr (kFixed) {
      drive_.step_fixed(s, cmd, o);  // the branch ArithDrive::step takes with Arith::kFixed
    } else {
      drive_.step(s, cmd, o);
    }
    // The duties are the drive's output (the PWM compare values): written in the step.
    for (int i = 0; i < fc::kPhases; ++i) out.duty[i] = o.duty[i];
    enabled_ = o.enable;
  }

  // Outside the measured window (kernel.hpp): the comparison's extra fields.
  void record_typed(OpenPhaseOutput& out) const {
    if constexpr (kFixed) {
      const fx::FixedDriveTelemetry& t = drive_.fixed_drive().fixed().telemetry();
      out.omega_est_rad_s = fx::bits_float(fx::to_float_bits(t.omega_rad_s));
      out.flags = drive_flags(t, enabled_);
    } else {
      const fc::DriveTelemetry<float>& t = drive_.telemetry();
      out.omega_est_rad_s = t.omega_rad_s;
      out.flags = drive_flags(t, enabled_);
    }
    out.open_phase = drive_.open_phase();
  }

 private:
  fa::ArithDrive drive_{};
  bool started_ = false;
  bool enabled_ = false;
};

OpenPhaseKernel g_kernel;

}  // namespace
}  // namespace fuelpump::pil::open_phase

namespace fuelpump::pil {
PilKernel& pil_kernel() { return open_phase::g_kernel; }
}  // namespace fuelpump::pil
