// Input trace of the open-phase kernels (firmware/targets/pil/open_phase): fuelpump-sim's
// closed loop over tools/scenarios/pil_trace.toml (104 000 periods) with phase b1 opened
// in the plant at 3.0 s (the 35 L/min hold; the step to 56 L/min at 3.5 s then runs on
// five phases). Each period's float sample and command as the frames carry them, and
// the phase the application has put its drive in (FirmwareApp's fault monitor finds the
// open phase, its fault hook calls set_open_phase before the drive step of the same
// period). While recording, the host build of the kernel is stepped on every record; the
// generator fails unless its duties equal the simulator's bit for bit on every period,
// the application stepped its drive on every period (no safe stop), and the drive ran on
// five phases for part of the trace.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "closed_loop.hpp"
#include "fuelpump/pil/host_trace_io.hpp"
#include "fuelpump/pil/kernel.hpp"
#include "pil_open_phase_kernel.hpp"

namespace fs = fuelpump::sim;
namespace fc = fuelpump::core;
namespace po = fuelpump::pil::open_phase;

namespace {
constexpr double kOpenAt_s = 3.0;
constexpr int kOpenPhase = 1;  // b1
}  // namespace

int main(int argc, char** argv) {
  const char* trace_path = nullptr;
  std::uint64_t steps = 0;
  if (!fuelpump::pil::parse_generator_args(argc, argv, trace_path, steps)) return 2;
  try {
    fs::Scenario sc = fs::load_scenario(fs::scenario_dir() + "/pil_trace.toml");
    const double period_s = 50e-6;
    sc.duration_s = static_cast<double>(steps - 1) * period_s;  // run rows = steps
    if (sc.duration_s <= kOpenAt_s) {
      std::fprintf(stderr, "%s: %llu steps end before the phase opens at %g s\n", argv[0],
                   static_cast<unsigned long long>(steps), kOpenAt_s);
      return 2;
    }
    fuelpump::plant::FaultEvent open{};
    open.kind = fuelpump::plant::FaultEvent::Kind::kPhaseOpen;
    open.at_s = kOpenAt_s;
    open.phase = kOpenPhase;
    sc.faults.push_back(open);

    fuelpump::pil::InputTraceWriter<po::OpenPhaseInput> trace(trace_path, steps);
    fuelpump::pil::PilKernel& kernel = fuelpump::pil::pil_kernel();
    kernel.reset();
    fs::RunOptions opt;
    opt.controller = static_cast<fc::ControllerKind>(FUELPUMP_PIL_CONTROLLER);
    opt.arith = FUELPUMP_PIL_ARITH_FIXED != 0 ? fuelpump::app::Arith::kFixed : fuelpump::app::Arith::kFloat;
    opt.keep_rows = false;
    po::OpenPhaseInput pending{};
    float sim_duty[6] = {};
    std::uint64_t written = 0, mismatches = 0, not_stepped = 0, five_phase = 0, wrong_phase = 0;
    std::int64_t entered_at = -1;
    // on_step, then on_period, once per period (closed_loop.cpp)
    opt.on_step = [&](const auto& s, const auto& cmd, const auto& out, const auto&) {
      pending = po::OpenPhaseInput{};
      std::memcpy(pending.i_phase_A, s.i_phase_A, sizeof pending.i_phase_A);
      pending.theta_m_rad = s.theta_m_rad;
      pending.vdc_V = s.vdc_V;
      pending.flowmeter_m3_s = s.flowmeter_m3_s;
      pending.flow_at_horizon_m3_s = cmd.flow_at_horizon_m3_s;
      pending.start_flow_m3_s = static_cast<float>(sc.start_flow_m3_s);
      pending.enable = cmd.enable ? 1U : 0U;
      std::memcpy(sim_duty, out.duty, sizeof sim_duty);
    };
    opt.on_period = [&](const fuelpump::app::FirmwareApp& fw, const fuelpump::plant::Plant&) {
      pending.open_phase = fw.drive().open_phase();
      if (!fw.last_step_ran()) ++not_stepped;
      if (pending.open_phase >= 0) {
        ++five_phase;
        if (entered_at < 0) entered_at = static_cast<std::int64_t>(written);
        if (pending.open_phase != kOpenPhase) ++wrong_phase;
      }
      if (written < steps && !trace.append(pending)) throw std::runtime_error("cannot write the trace");
      ++written;
      po::OpenPhaseOutput k{};
      kernel.step(&pending, &k);
      kernel.record(&k);
      if (std::memcmp(k.duty, sim_duty, sizeof k.duty) != 0 || k.open_phase != pending.open_phase) ++mismatches;
    };
    fs::run_closed_loop(sc, opt);
    if (written != steps || !trace.finish()) {
      std::fprintf(stderr, "%s: %llu records for %llu steps\n", argv[0], static_cast<unsigned long long>(written),
                   static_cast<unsigned long long>(steps));
      return 1;
    }
    std::printf("%s: %llu steps of %s (%s), phase %d opened in the plant at step %llu, the drive on five phases"
                " from step %lld (%llu steps, wrong phase in %llu), drive not stepped in %llu,"
                " kernel != simulator in %llu\n",
                argv[1], static_cast<unsigned long long>(steps), fs::controller_name(opt.controller),
                fuelpump::app::arith_name(opt.arith), kOpenPhase,
                static_cast<unsigned long long>(kOpenAt_s / period_s + 0.5), static_cast<long long>(entered_at),
                static_cast<unsigned long long>(five_phase), static_cast<unsigned long long>(wrong_phase),
                static_cast<unsigned long long>(not_stepped), static_cast<unsigned long long>(mismatches));
    return mismatches == 0 && not_stepped == 0 && five_phase > 0 && wrong_phase == 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", argv[0], e.what());
    return 1;
  }
}
