// Input trace of the fixed-point drive kernels (firmware/targets/pil/drive_fixed):
// fuelpump-sim's closed loop with --arith fixed over tools/scenarios/pil_trace.toml
// (the float drive kernels' scenario, 104 000 periods), each period's float sensor
// sample and command converted at the fixed drive's float boundary exactly as
// fixed_drive_float.hpp does it (currents Q24, angle from Q27 radians, Vdc Q20, flows
// Q40). The host build of the kernel runs on every record; the generator fails unless
// its duties equal the simulator's bit for bit on every period and no boundary
// conversion saturated.
#include <cstdint>
#include <cstdio>
#include <cstring>

#include "closed_loop_trace.hpp"
#include "fuelpump/core/fixed/fixed_float.hpp"
#include "fuelpump/core/fixed_drive.hpp"
#include "fuelpump/pil/kernel.hpp"
#include "pil_drive_fixed_kernel.hpp"

namespace fs = fuelpump::sim;
namespace fx = fuelpump::core::fixed;
namespace pd = fuelpump::pil::drive_fixed;
namespace pt = fuelpump::pil::trace;

int main(int argc, char** argv) {
  return pt::generator_main(argc, argv, [&](const char* trace_path, std::uint64_t steps) {
    const fs::Scenario sc = pt::pil_scenario(steps);
    pt::ClosedLoopTrace<pd::DriveFixedInput> trace(trace_path, steps);
    fuelpump::pil::PilKernel& kernel = fuelpump::pil::pil_kernel();
    kernel.reset();
    fx::SatCounter boundary{};
    const std::int32_t start_flow = fx::from_float<40>(static_cast<float>(sc.start_flow_m3_s), boundary).raw();
    std::uint64_t mismatches = 0;
    std::uint64_t limited = 0;
    std::uint32_t events = 0;
    fs::RunOptions opt;
    opt.controller = static_cast<fuelpump::core::ControllerKind>(FUELPUMP_PIL_CONTROLLER);
    opt.arith = fuelpump::app::Arith::kFixed;
    opt.on_step = [&](const auto& s, const auto& cmd, const auto& out, const auto& tel) {
      pd::DriveFixedInput in{};
      for (int i = 0; i < 6; ++i) in.i_phase_q24[i] = fx::from_float<24>(s.i_phase_A[i], boundary).raw();
      in.theta_m_turns = fx::angle_from_radians(fx::from_float<27>(s.theta_m_rad, boundary)).turns_u32;
      in.vdc_q20 = fx::from_float<20>(s.vdc_V, boundary).raw();
      in.flowmeter_q40 = fx::from_float<40>(s.flowmeter_m3_s, boundary).raw();
      in.flow_at_horizon_q40 = fx::from_float<40>(cmd.flow_at_horizon_m3_s, boundary).raw();
      in.start_flow_q40 = start_flow;
      in.enable = cmd.enable ? 1U : 0U;
      trace.append(in);
      pd::DriveFixedOutput k{};
      kernel.step(&in, &k);
      kernel.record(&k);
      for (int i = 0; i < 6; ++i) {
        const float duty = fx::to_float(fx::Unit::from_raw(k.duty_q30[i]));
        if (std::memcmp(&duty, &out.duty[i], sizeof duty) != 0) {
          ++mismatches;
          break;
        }
      }
      limited += tel.voltage_limited ? 1U : 0U;
      events = k.arithmetic_events;
    };
    fs::run_closed_loop(sc, opt);
    if (!trace.finish(argv[0])) return 1;
    std::printf("%s: %llu steps of %s (fixed), voltage limit active in %llu, kernel != simulator in %llu,"
                " boundary conversion events %u, arithmetic events in the kernel %u\n",
                argv[1], static_cast<unsigned long long>(steps), fs::controller_name(opt.controller),
                static_cast<unsigned long long>(limited), static_cast<unsigned long long>(mismatches),
                boundary.total(), events);
    return mismatches == 0 && boundary.clean() ? 0 : 1;
  });
}
