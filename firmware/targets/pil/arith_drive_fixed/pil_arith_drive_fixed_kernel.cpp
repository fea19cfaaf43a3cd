#include "pil_arith_drive_fixed_kernel.hpp"

#include "fuelpump/app/arith_drive.hpp"
#include "fuelpump/pil/kernel.hpp"
#include "fuelpump_preview_gains_default.hpp"

#ifndef FUELPUMP_PIL_CONTROLLER
#error "FUELPUMP_PIL_CONTROLLER must be 0 (pi), 1 (smc) or 2 (pasmc)"
#endif

namespace fuelpump::pil::arith_drive_fixed {
namespace {

namespace fa = fuelpump::app;
namespace fc = fuelpump::core;

class ArithDriveFixedKernel final : public TypedPilKernel<ArithDriveFixedKernel, ArithDriveInput, ArithDriveOutput> {
 public:
  // Configuration converts the float design to the Q formats (double arithmetic, once):
  // not part of the step.
  void reset() override {
    fc::DriveConfig<float> cfg{};
    cfg.controller = static_cast<fc::ControllerKind>(FUELPUMP_PIL_CONTROLLER);
    cfg.preview = fc::generated::kPreviewGainsDefault;
    drive_.configure(cfg, fa::Arith::kFixed);
    started_ = false;
  }

  void step_typed(const ArithDriveInput& in, ArithDriveOutput& out) {
    fc::SensorInputs<float> s{};
    for (int i = 0; i < fc::kPhases; ++i) s.i_phase_A[i] = in.i_phase_A[i];
    s.theta_m_rad = in.theta_m_rad;
    s.vdc_V = in.vdc_V;
    s.flowmeter_m3_s = in.flowmeter_m3_s;
    if (!started_) {  // first record: the steady start, as fuelpump-sim does it
      drive_.reset_steady_fixed(in.start_flow_m3_s, s);
      started_ = true;
    }
    const fc::DriveCommand<float> cmd{in.flow_at_horizon_m3_s, in.enable != 0U};
    fc::DriveOutput<float> o{};
    drive_.step_fixed(s, cmd, o);  // the branch ArithDrive::step takes with Arith::kFixed
    for (int i = 0; i < fc::kPhases; ++i) out.duty[i] = o.duty[i];
    out.omega_est_rad_s = fuelpump::core::fixed::bits_float(
        fuelpump::core::fixed::to_float_bits(drive_.fixed_drive().fixed().telemetry().omega_rad_s));
    const fuelpump::core::fixed::FixedDriveTelemetry& t = drive_.fixed_drive().fixed().telemetry();
    out.flags = drive_flags(t, o.enable);
  }

 private:
  fa::ArithDrive drive_{};
  bool started_ = false;
};

ArithDriveFixedKernel g_kernel;

}  // namespace
}  // namespace fuelpump::pil::arith_drive_fixed

namespace fuelpump::pil {
PilKernel& pil_kernel() { return arith_drive_fixed::g_kernel; }
}  // namespace fuelpump::pil
