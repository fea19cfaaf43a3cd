// Input trace of the control core's PIL kernel, recorded from the closed loop on
// the host: fuelpump-sim's own run (plant emulator + Drive<float>) of the PIL
// scenario, with the controller of this build. While recording, the host build
// of the kernel is stepped on the same records and must answer exactly what
// the simulator's drive answered: the kernel is the simulator's firmware.
//
//   pil_trace_drive_<controller> <trace file> <steps>
#include <cstdint>
#include <cstdio>
#include <cstring>

#include "closed_loop_trace.hpp"
#include "fuelpump/pil/kernel.hpp"
#include "pil_drive_kernel.hpp"

namespace fs = fuelpump::sim;
namespace pd = fuelpump::pil::drive;
namespace pt = fuelpump::pil::trace;

int main(int argc, char** argv) {
  return pt::generator_main(argc, argv, [&](const char* trace_path, std::uint64_t steps) {
    const fs::Scenario sc = pt::pil_scenario(steps);
    pt::ClosedLoopTrace<pd::DriveInput> trace(trace_path, steps);
    fuelpump::pil::PilKernel& kernel = fuelpump::pil::pil_kernel();
    kernel.reset();
    std::uint64_t mismatches = 0;
    std::uint64_t limited = 0;
    fs::RunOptions opt;
    opt.controller = static_cast<fuelpump::core::ControllerKind>(FUELPUMP_PIL_CONTROLLER);
    opt.on_step = [&](const auto& s, const auto& cmd, const auto& out, const auto& tel) {
      pd::DriveInput in{};
      pt::set_float_period(in, s, cmd, sc);
      trace.append(in);
      pd::DriveOutput k{};
      kernel.step(&in, &k);
      kernel.record(&k);
      if (std::memcmp(k.duty, out.duty, sizeof k.duty) != 0) ++mismatches;
      limited += tel.voltage_limited ? 1U : 0U;
    };
    fs::run_closed_loop(sc, opt);
    if (!trace.finish(argv[0])) return 1;
    std::printf("%s: %llu steps of %s, voltage limit active in %llu, kernel != simulator in %llu\n", argv[1],
                static_cast<unsigned long long>(steps), fs::controller_name(opt.controller),
                static_cast<unsigned long long>(limited), static_cast<unsigned long long>(mismatches));
    return mismatches == 0 ? 0 : 1;
  });
}
