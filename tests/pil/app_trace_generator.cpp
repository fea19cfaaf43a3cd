// Input trace of the application's PIL kernel, recorded from the closed loop on
// the host: fuelpump-sim's own run (plant emulator + FirmwareApp) of the PIL
// scenario with the controller of this build. Each record carries the period's
// sensor sample, the clock and the command frames the engine controller sent
// for that period. on_step does not hand out those frames, so they are derived
// here by the rule of tools/sim/closed_loop.cpp (EngineCommands, same encoding
// and alive counters): DriveControl at t = 0 and every 200 periods, a
// FuelCommand for t + l_y while the application is not running and on every
// period that ends a slow period. While recording, the host build of the kernel
// is stepped on the same records and must answer exactly what the simulator's
// application answered (duties and enable, every period): the check that the
// derived frames are the ones the simulator sent.
//
//   pil_trace_app_<controller> <trace file> <steps>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

#include "closed_loop_trace.hpp"
#include "engine_link.hpp"
#include "fuelpump/app/protocol_link.hpp"
#include "fuelpump/pil/kernel.hpp"
#include "fuelpump/protocol/codec.hpp"
#include "fuelpump/protocol/e2e.hpp"
#include "pil_app_kernel.hpp"

namespace fs = fuelpump::sim;
namespace pa = fuelpump::pil::app;
namespace pr = fuelpump::protocol;
namespace pt = fuelpump::pil::trace;

namespace {

constexpr std::uint64_t kControlEverySteps = 200;  // closed_loop.cpp: DriveControl every 10 ms

void put_frame(pa::AppInput& in, const fuelpump::hal::CanFrame& f) {
  if (in.frame_count >= pa::kMaxFramesPerPeriod || f.fd || f.len > sizeof in.frames[0].data) {
    throw std::runtime_error("a command frame does not fit the record");
  }
  pa::CommandFrame& r = in.frames[in.frame_count++];
  r.id = f.id;
  r.len = f.len;
  std::memcpy(r.data, f.data, sizeof r.data);
}

}  // namespace

int main(int argc, char** argv) {
  return pt::generator_main(argc, argv, [&](const char* trace_path, std::uint64_t steps) {
    fs::RunOptions opt;
    opt.controller = static_cast<fuelpump::core::ControllerKind>(FUELPUMP_PIL_CONTROLLER);
    opt.keep_rows = false;
#if defined(FUELPUMP_PIL_ARITH_FIXED) && FUELPUMP_PIL_ARITH_FIXED
    opt.arith = fuelpump::app::Arith::kFixed;  // app_fixed_<ctrl>: the closed loop with the fixed drive
#endif
    // The engine controller's timing, as run_closed_loop derives it.
    fuelpump::design::DesignResult design;
    const fuelpump::core::DriveConfig<float> cfg = fs::make_drive_config(opt, &design);
    const double pwm_hz = std::round(1.0 / static_cast<double>(cfg.pwm_period_s));
    const double period_s = 1.0 / pwm_hz;  // the plant's period (its sample time t_s = k * period_s)
    const auto period_us = static_cast<std::uint64_t>(std::llround(1e6 / pwm_hz));
    const double preview_s =
        static_cast<double>(design.preview_steps) * static_cast<double>(cfg.slow_divider) / pwm_hz;
    const fs::Scenario sc = pt::pil_scenario(steps, period_s);
    if (static_cast<double>(steps) * static_cast<double>(period_us) >= 4294967296.0) {
      throw std::runtime_error("the trace's clock would not fit 32 bits");
    }

    pt::ClosedLoopTrace<pa::AppInput> trace(trace_path, steps);
    fuelpump::pil::PilKernel& kernel = fuelpump::pil::pil_kernel();
    kernel.reset();
    std::uint64_t k = 0;  // period
    std::uint8_t control_counter = 0;
    std::uint8_t fuel_counter = 0;
    bool running = false;        // the application's state after the previous period
    std::uint64_t run_steps = 0;  // FirmwareApp::run_steps() after the previous period
    std::uint64_t mismatches = 0;
    std::uint64_t command_periods = 0;
    std::uint64_t telemetry_periods = 0;
    opt.on_step = [&](const auto& s, const auto&, const auto& out, const auto&) {
      pa::AppInput in{};
      pt::set_float_sample(in, s);
      in.now_us = static_cast<std::uint32_t>(k * period_us);
      if (k % kControlEverySteps == 0) {  // k = 0: the one sent before the loop
        pr::DriveControl c{};
        c.enable = true;
        c.controller = fuelpump::app::to_protocol_controller(opt.controller);
        fuelpump::hal::CanFrame f{};
        pr::encode(c, control_counter, f);
        control_counter = pr::next_alive_counter(control_counter);
        put_frame(in, f);
      }
      if (!running || run_steps % cfg.slow_divider == cfg.slow_divider - 1U) {
        const double t_s = static_cast<double>(k) * period_s;
        fuelpump::hal::CanFrame f{};
        if (!fuelpump::hil::encode_fuel_command(sc.flow_command_m3_s(t_s + preview_s), preview_s, fuel_counter, f)) {
          throw std::runtime_error("a demanded flow outside the FuelCommand range");
        }
        fuel_counter = pr::next_alive_counter(fuel_counter);
        put_frame(in, f);
      }
      trace.append(in);
      pa::AppOutput o{};
      kernel.step(&in, &o);
      const bool enabled = (o.flags & pa::kFlagEnabled) != 0U;
      if (std::memcmp(o.duty, out.duty, sizeof o.duty) != 0 || enabled != out.enable) ++mismatches;
      command_periods += in.frame_count > 0U ? 1U : 0U;
      telemetry_periods += o.frames_sent > 0U ? 1U : 0U;
      // the application's state for the next period's commands (enable <=> running after the step)
      run_steps = out.enable ? (running ? run_steps + 1U : 1U) : 0U;
      running = out.enable;
      ++k;
    };
    fs::run_closed_loop(sc, opt);
    if (!trace.finish(argv[0])) return 1;
    std::printf("%s: %llu steps of %s, %llu with command frames, %llu with telemetry, kernel != simulator in %llu\n",
                argv[1], static_cast<unsigned long long>(steps), fs::controller_name(opt.controller),
                static_cast<unsigned long long>(command_periods), static_cast<unsigned long long>(telemetry_periods),
                static_cast<unsigned long long>(mismatches));
    return mismatches == 0 ? 0 : 1;
  });
}
