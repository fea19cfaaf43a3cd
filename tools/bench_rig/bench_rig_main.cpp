// fuelpump-bench-rig-inproc: the in-process figures of tools/bench-rig (issue 14).
//
// For one scenario and each controller asked for, prints one JSON object per line:
// --arith fixed: the firmware's control core in fixed point (as fuelpump-sim --arith fixed).
//   sim_s          wall time of the whole closed loop (run_closed_loop, as
//                  fuelpump-sim --scenario runs it, no CSV), best of --repeat
//   ratio          simulated seconds / sim_s (how many times faster than real time)
//   plant_s        wall time of the plant alone on the same commands: the duties the
//                  firmware gave in that run, replayed with the calls the loop makes
//                  per period without a trace (sample, step)
//   plant_step_s / plant_sample_s   the same two calls timed separately (each alone
//                  over the whole run), the profile summary
//   plant_outputs_s  outputs() alone over the run: the loop calls it only for a
//                  trace row (--csv or kept rows), not in these timings
//   rest_s         sim_s - plant_s: the firmware (FirmwareApp + Drive), the engine
//                  controller's frames and the loop's own bookkeeping
//   cpu_*          the same figures in this thread's CPU time (CLOCK_THREAD_CPUTIME_ID):
//                  on a shared machine the wall clock also counts the time other
//                  processes had the core; the CPU time does not (caches still suffer)
// A benchmark: figures only, never a verdict on time.
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "closed_loop.hpp"
#include "fuelpump/cli/cli.hpp"
#include "fuelpump/plant/plant.hpp"

namespace sim = fuelpump::sim;
namespace plant = fuelpump::plant;
namespace core = fuelpump::core;

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

double thread_cpu_s() {
  timespec ts{};
  ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct Timing {
  double wall_s = 1e300;
  double cpu_s = 1e300;
  void keep_best(double wall, double cpu) {
    wall_s = std::min(wall_s, wall);
    cpu_s = std::min(cpu_s, cpu);
  }
};

// The duties the firmware gave in one run, one per PWM period.
std::vector<plant::InverterCommand> record_commands(const fuelpump::rig::Scenario& sc, sim::RunOptions opt) {
  std::vector<plant::InverterCommand> cmds;
  opt.keep_rows = false;
  opt.on_step = [&cmds](const core::SensorInputs<sim::Scalar>&, const core::DriveCommand<sim::Scalar>&,
                        const core::DriveOutput<sim::Scalar>& out, const core::DriveTelemetry<sim::Scalar>&) {
    plant::InverterCommand c;
    for (std::size_t i = 0; i < 6; ++i) c.duty[i] = static_cast<double>(out.duty[i]);
    c.enable = out.enable;
    cmds.push_back(c);
  };
  (void)sim::run_closed_loop(sc, opt);
  return cmds;
}

enum class Calls { All, Step, Sample, Outputs };

// Replays the commands into a fresh plant, making the calls the loop makes.
void replay(const plant::PlantParams& pp, double start_flow_m3_s, const std::vector<plant::InverterCommand>& cmds,
            Calls calls, double* sink, Timing& best) {
  plant::Plant p(pp);
  p.reset_steady(start_flow_m3_s);
  double acc = 0.0;
  const double c0 = thread_cpu_s();
  const auto t0 = Clock::now();
  for (std::size_t k = 0; k + 1 < cmds.size(); ++k) {
    if (calls == Calls::All || calls == Calls::Sample) acc += p.sample().i_phase_A[0];
    if (calls == Calls::Outputs) acc += p.outputs().Qout_m3_s;  // a trace row's, not in All
    if (calls == Calls::All || calls == Calls::Step) p.step(cmds[k]);
  }
  best.keep_best(seconds_since(t0), thread_cpu_s() - c0);
  *sink += acc;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fuelpump-bench-rig-inproc: in-process speed of the closed loop and of the plant (tools/bench-rig)",
               "fuelpump-bench-rig-inproc"};
  std::string scenario_path;
  std::vector<std::string> controllers{"pi", "smc", "pasmc"};
  int repeat = 3;
  std::string arith = "float";
  app.add_option("--arith", arith, "the firmware core's arithmetic: float (default) or fixed")
      ->check(CLI::IsMember({"float", "fixed"}));
  app.add_option("--scenario", scenario_path, "scenario file (TOML)")->required()->check(fuelpump::cli::input_file(1U << 20U));
  app.add_option("--controller", controllers, "pi, smc, pasmc (repeatable; default all three)")
      ->check(CLI::IsMember({"pi", "smc", "pasmc"}));
  app.add_option("--repeat", repeat, "runs of each timing, the best is printed (default 3)")
      ->check(CLI::Range(1, 100));
  if (const int rc = fuelpump::cli::parse(app, argc, argv); rc >= 0) return rc;

  try {
    const fuelpump::rig::Scenario sc = fuelpump::rig::load_scenario(scenario_path);
    double sink = 0.0;
    for (const std::string& name : controllers) {
      sim::RunOptions opt;
      opt.controller = sim::parse_controller(name);
      opt.arith = sim::parse_arith(arith);
      opt.keep_rows = false;
      Timing loop;
      for (int r = 0; r < repeat; ++r) {
        const double c0 = thread_cpu_s();
        const auto t0 = Clock::now();
        const sim::RunResult res = sim::run_closed_loop(sc, opt);
        loop.keep_best(seconds_since(t0), thread_cpu_s() - c0);
        sink += res.metrics.rise_time_s.value_or(0.0);
      }
      const double sim_s = loop.wall_s;
      const std::vector<plant::InverterCommand> cmds = record_commands(sc, opt);
      const core::DriveConfig<sim::Scalar> cfg = sim::make_drive_config(opt, nullptr);
      const plant::PlantParams pp = sim::scenario_plant(sc, opt, cfg);
      Timing t[4];
      const Calls kinds[4] = {Calls::All, Calls::Step, Calls::Sample, Calls::Outputs};
      for (int r = 0; r < repeat; ++r)
        for (int i = 0; i < 4; ++i) replay(pp, sc.start_flow_m3_s, cmds, kinds[i], &sink, t[i]);
      const double best[4] = {t[0].wall_s, t[1].wall_s, t[2].wall_s, t[3].wall_s};
      const double periods = static_cast<double>(cmds.size() - 1);
      const double sim_time_s = sc.duration_s;
      std::printf(
          "{\"controller\": \"%s\", \"arith\": \"%s\", \"scenario\": \"%s\", \"simulated_s\": %.6g, \"periods\": %.0f, "
          "\"substeps_per_pwm\": %d, \"sim_s\": %.6g, \"ratio\": %.4g, \"plant_s\": %.6g, \"plant_ratio\": %.4g, "
          "\"plant_step_s\": %.6g, \"plant_sample_s\": %.6g, \"plant_outputs_s\": %.6g, \"rest_s\": %.6g, "
          "\"plant_step_ns\": %.1f, \"cpu_sim_s\": %.6g, \"cpu_ratio\": %.4g, \"cpu_plant_s\": %.6g, "
          "\"cpu_plant_ratio\": %.4g, \"cpu_rest_s\": %.6g, \"cpu_plant_step_ns\": %.1f}\n",
          name.c_str(), arith.c_str(), sc.name.c_str(), sim_time_s, periods, pp.integration.substeps_per_pwm, sim_s,
          sim_time_s / sim_s, best[0], sim_time_s / best[0], best[1], best[2], best[3], sim_s - best[0],
          best[1] / periods * 1e9, loop.cpu_s, sim_time_s / loop.cpu_s, t[0].cpu_s, sim_time_s / t[0].cpu_s,
          loop.cpu_s - t[0].cpu_s, t[1].cpu_s / periods * 1e9);
      std::fflush(stdout);
    }
    if (sink == 12345.678) std::puts("");  // keeps the timed work from being optimised away
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuelpump-bench-rig-inproc: %s\n", e.what());
    return 1;
  }
  return 0;
}
