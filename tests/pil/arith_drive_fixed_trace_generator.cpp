// Input trace of the application's fixed drive path kernels
// (firmware/targets/pil/arith_drive_fixed): fuelpump-sim's closed loop with --arith
// fixed over tools/scenarios/pil_trace.toml (104 000 periods), each period's float
// sample and command as the frames carry them. While recording, the host build of the
// kernel (ArithDrive::step_fixed, the integer float boundary) and a
// core::fixed::FixedDriveFloat (the double-based boundary) are stepped on the same
// records; the generator fails unless the kernel's duties equal both the simulator's
// and FixedDriveFloat's bit for bit on every period.
#include <cstdint>
#include <cstdio>
#include <cstring>

#include "closed_loop_trace.hpp"
#include "fuelpump/core/fixed_drive_float.hpp"
#include "fuelpump/pil/kernel.hpp"
#include "fuelpump_preview_gains_default.hpp"
#include "pil_arith_drive_fixed_kernel.hpp"

namespace fs = fuelpump::sim;
namespace fc = fuelpump::core;
namespace fx = fuelpump::core::fixed;
namespace pa = fuelpump::pil::arith_drive_fixed;
namespace pt = fuelpump::pil::trace;

int main(int argc, char** argv) {
  return pt::generator_main(argc, argv, [&](const char* trace_path, std::uint64_t steps) {
    const fs::Scenario sc = pt::pil_scenario(steps);
    pt::ClosedLoopTrace<pa::ArithDriveInput> trace(trace_path, steps);
    fuelpump::pil::PilKernel& kernel = fuelpump::pil::pil_kernel();
    kernel.reset();
    fs::RunOptions opt;
    opt.controller = static_cast<fc::ControllerKind>(FUELPUMP_PIL_CONTROLLER);
    opt.arith = fuelpump::app::Arith::kFixed;
    fx::FixedDriveFloat ref;  // the double-based boundary, an independent twin
    fc::DriveConfig<float> cfg{};
    cfg.controller = opt.controller;
    cfg.preview = fc::generated::kPreviewGainsDefault;
    ref.configure(cfg);
    std::uint64_t vs_sim = 0, vs_ref = 0, enabled = 0;
    opt.on_step = [&](const auto& s, const auto& cmd, const auto& out, const auto&) {
      pa::ArithDriveInput in{};
      pt::set_float_period(in, s, cmd, sc);
      fc::SensorInputs<float> fs_{};
      pt::set_float_sample(fs_, s);
      if (trace.written() == 0) ref.reset_steady(in.start_flow_m3_s, fs_);
      trace.append(in);
      pa::ArithDriveOutput k{};
      kernel.step(&in, &k);
      fc::DriveOutput<float> r{};
      ref.step(fs_, fc::DriveCommand<float>{in.flow_at_horizon_m3_s, in.enable != 0U}, r);
      if (std::memcmp(k.duty, out.duty, sizeof k.duty) != 0) ++vs_sim;
      if (std::memcmp(k.duty, r.duty, sizeof k.duty) != 0) ++vs_ref;
      enabled += (k.flags & fuelpump::pil::kFlagEnabled) != 0U ? 1U : 0U;
    };
    fs::run_closed_loop(sc, opt);
    if (!trace.finish(argv[0])) return 1;
    std::printf("%s: %llu steps of %s (the application's fixed path), enabled in %llu, kernel != simulator in %llu,"
                " kernel != FixedDriveFloat in %llu\n",
                argv[1], static_cast<unsigned long long>(steps), fs::controller_name(opt.controller),
                static_cast<unsigned long long>(enabled), static_cast<unsigned long long>(vs_sim),
                static_cast<unsigned long long>(vs_ref));
    return vs_sim == 0 && vs_ref == 0 && enabled > 0 ? 0 : 1;
  });
}
