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
#include <cstring>

#include "closed_loop_trace.hpp"
#include "fuelpump/pil/kernel.hpp"
#include "pil_open_phase_kernel.hpp"

namespace fs = fuelpump::sim;
namespace fc = fuelpump::core;
namespace po = fuelpump::pil::open_phase;
namespace pt = fuelpump::pil::trace;

namespace {
constexpr double kOpenAt_s = 3.0;
constexpr int kOpenPhase = 1;  // b1
}  // namespace

int main(int argc, char** argv) {
  return pt::generator_main(argc, argv, [&](const char* trace_path, std::uint64_t steps) {
    fs::Scenario sc = pt::pil_scenario(steps);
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

    pt::ClosedLoopTrace<po::OpenPhaseInput> trace(trace_path, steps);
    fuelpump::pil::PilKernel& kernel = fuelpump::pil::pil_kernel();
    kernel.reset();
    fs::RunOptions opt;
    opt.controller = static_cast<fc::ControllerKind>(FUELPUMP_PIL_CONTROLLER);
    opt.arith = FUELPUMP_PIL_ARITH_FIXED != 0 ? fuelpump::app::Arith::kFixed : fuelpump::app::Arith::kFloat;
    opt.keep_rows = false;
    po::OpenPhaseInput pending{};
    float sim_duty[6] = {};
    std::uint64_t mismatches = 0, not_stepped = 0, five_phase = 0, wrong_phase = 0;
    std::int64_t entered_at = -1;
    // on_step, then on_period, once per period (closed_loop.cpp)
    opt.on_step = [&](const auto& s, const auto& cmd, const auto& out, const auto&) {
      pending = po::OpenPhaseInput{};
      pt::set_float_period(pending, s, cmd, sc);
      std::memcpy(sim_duty, out.duty, sizeof sim_duty);
    };
    opt.on_period = [&](const fuelpump::app::FirmwareApp& fw, const fuelpump::plant::Plant&) {
      pending.open_phase = fw.drive().open_phase();
      if (!fw.last_step_ran()) ++not_stepped;
      if (pending.open_phase >= 0) {
        ++five_phase;
        if (entered_at < 0) entered_at = static_cast<std::int64_t>(trace.written());
        if (pending.open_phase != kOpenPhase) ++wrong_phase;
      }
      trace.append(pending);
      po::OpenPhaseOutput k{};
      kernel.step(&pending, &k);
      kernel.record(&k);
      if (std::memcmp(k.duty, sim_duty, sizeof k.duty) != 0 || k.open_phase != pending.open_phase) ++mismatches;
    };
    fs::run_closed_loop(sc, opt);
    if (!trace.finish(argv[0])) return 1;
    std::printf("%s: %llu steps of %s (%s), phase %d opened in the plant at step %llu, the drive on five phases"
                " from step %lld (%llu steps, wrong phase in %llu), drive not stepped in %llu,"
                " kernel != simulator in %llu\n",
                argv[1], static_cast<unsigned long long>(steps), fs::controller_name(opt.controller),
                fuelpump::app::arith_name(opt.arith), kOpenPhase,
                static_cast<unsigned long long>(kOpenAt_s / pt::kPwmPeriod_s + 0.5), static_cast<long long>(entered_at),
                static_cast<unsigned long long>(five_phase), static_cast<unsigned long long>(wrong_phase),
                static_cast<unsigned long long>(not_stepped), static_cast<unsigned long long>(mismatches));
    return mismatches == 0 && not_stepped == 0 && five_phase > 0 && wrong_phase == 0 ? 0 : 1;
  });
}
