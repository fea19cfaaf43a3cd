// Input trace of the control core's PIL kernel, recorded from the closed loop on
// the host: fuelpump-sim's own run (plant emulator + Drive<float>) of the PIL
// scenario, with the controller of this build. While recording, the host build
// of the kernel is stepped on the same records and must answer exactly what
// the simulator's drive answered: the kernel is the simulator's firmware.
//
//   pil_trace_drive_<controller> <trace file> <steps>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "closed_loop.hpp"
#include "fuelpump/pil/host_trace_io.hpp"
#include "fuelpump/pil/kernel.hpp"
#include "pil_drive_kernel.hpp"

namespace fs = fuelpump::sim;
namespace pd = fuelpump::pil::drive;

int main(int argc, char** argv) {
  const char* trace_path = nullptr;
  std::uint64_t steps = 0;
  if (!fuelpump::pil::parse_generator_args(argc, argv, trace_path, steps)) return 2;
  try {
    fs::Scenario sc = fs::load_scenario(fs::scenario_dir() + "/pil_trace.toml");
    const double period_s = 50e-6;
    sc.duration_s = static_cast<double>(steps - 1) * period_s;  // run rows = steps
    fuelpump::pil::InputTraceWriter<pd::DriveInput> trace(trace_path, steps);
    fuelpump::pil::PilKernel& kernel = fuelpump::pil::pil_kernel();
    kernel.reset();
    std::uint64_t written = 0;
    std::uint64_t mismatches = 0;
    std::uint64_t limited = 0;
    fs::RunOptions opt;
    opt.controller = static_cast<fuelpump::core::ControllerKind>(FUELPUMP_PIL_CONTROLLER);
    opt.on_step = [&](const auto& s, const auto& cmd, const auto& out, const auto& tel) {
      pd::DriveInput in{};
      std::memcpy(in.i_phase_A, s.i_phase_A, sizeof in.i_phase_A);
      in.theta_m_rad = s.theta_m_rad;
      in.vdc_V = s.vdc_V;
      in.flowmeter_m3_s = s.flowmeter_m3_s;
      in.flow_at_horizon_m3_s = cmd.flow_at_horizon_m3_s;
      in.start_flow_m3_s = static_cast<float>(sc.start_flow_m3_s);
      in.enable = cmd.enable ? 1U : 0U;
      if (written < steps && !trace.append(in)) throw std::runtime_error("cannot write the trace");
      ++written;
      pd::DriveOutput k{};
      kernel.step(&in, &k);
      kernel.record(&k);
      if (std::memcmp(k.duty, out.duty, sizeof k.duty) != 0) ++mismatches;
      limited += tel.voltage_limited ? 1U : 0U;
    };
    fs::run_closed_loop(sc, opt);
    if (written != steps || !trace.finish()) {
      std::fprintf(stderr, "%s: %llu records for %llu steps\n", argv[0], static_cast<unsigned long long>(written),
                   static_cast<unsigned long long>(steps));
      return 1;
    }
    std::printf("%s: %llu steps of %s, voltage limit active in %llu, kernel != simulator in %llu\n", argv[1],
                static_cast<unsigned long long>(steps), fs::controller_name(opt.controller),
                static_cast<unsigned long long>(limited), static_cast<unsigned long long>(mismatches));
    return mismatches == 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", argv[0], e.what());
    return 1;
  }
}
