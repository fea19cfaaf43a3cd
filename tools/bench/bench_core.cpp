// fuelpump-bench: microbenchmarks of the control core's per-period work.
//
//   BM_DriveFast/<ctrl>        one iteration = exactly one Drive<float>::step that does
//                              not run the slow loop
//   BM_DriveSlowPeriod/<ctrl>  one iteration = exactly slow_divider (10) steps with the
//                              default config: 9 fast steps and 1 step with the slow loop
//   BM_DriveSlowStep/<ctrl>    the same 10 steps timed one by one: the slow part is the
//                              slow-tick step minus the mean fast step of the same drive
//   BM_<Ctrl>FastStep / BM_<Ctrl>SlowStep   the controller classes' own steps
//
// The fast-only drive is the default config except slow_divider = 2^32 - 1, so
// its slow tick (tick 2^32 - 2) never comes within a run. The fast path reads
// the divider only in that modulo; the slow loop's constants it changes are not
// read by the fast path. The slow step's cost is then derived two ways:
// T(slow period) - 10 T(fast), and per step (BM_DriveSlowStep).
//
// Inputs: the synthetic steady 56 L/min stream of fuelpump-rtloop. Figures are
// printed, never judged: no pass/fail on time anywhere.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "fuelpump/core/drive.hpp"
#include "fuelpump/rtloop/synthetic_stream.hpp"

namespace fc = fuelpump::core;
namespace rl = fuelpump::rtloop;

namespace {

constexpr double kPeriod_s = 50e-6;  // the 20 kHz budget the shares are of

struct DriveFixture {
  DriveFixture(fc::ControllerKind kind, std::uint32_t slow_divider)
      : cfg(make_cfg(kind, slow_divider)), stream(cfg, rl::kRatedFlow_m3_s, rl::kBusVoltage_V) {
    drive = std::make_unique<fc::Drive<float>>();
    rl::prepare_drive(*drive, cfg, stream);
    cmd = stream.command();
  }
  static fc::DriveConfig<float> make_cfg(fc::ControllerKind kind, std::uint32_t slow_divider) {
    fc::DriveConfig<float> c{};
    c.controller = kind;
    c.slow_divider = slow_divider;
    return c;
  }
  void step() {
    drive->step(stream.at(index), cmd, out);
    index = index + 1U == stream.point().steps_per_revolution ? 0U : index + 1U;
  }
  fc::DriveConfig<float> cfg;
  rl::SyntheticSensorStream stream;
  std::unique_ptr<fc::Drive<float>> drive;
  fc::DriveCommand<float> cmd{};
  fc::DriveOutput<float> out{};
  std::uint64_t index = 0;
};

// Wall time of the timed loop, for the per-step counters (real time, like the
// summary; the library's rate counters would divide by CPU time instead).
class LoopTimer {
 public:
  LoopTimer() : t0_(std::chrono::steady_clock::now()) {}
  double seconds() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count(); }

 private:
  std::chrono::steady_clock::time_point t0_;
};

void set_step_counters(benchmark::State& state, const LoopTimer& timer, double steps_per_iteration) {
  const double per_step_s = timer.seconds() / (static_cast<double>(state.iterations()) * steps_per_iteration);
  state.counters["ns_per_step"] = per_step_s * 1e9;
  state.counters["pct_of_50us"] = per_step_s / kPeriod_s * 100.0;
}

void BM_DriveFast(benchmark::State& state, fc::ControllerKind kind) {
  DriveFixture f(kind, std::numeric_limits<std::uint32_t>::max());
  const LoopTimer timer;
  for (auto _ : state) {
    f.step();
    benchmark::DoNotOptimize(f.out);
  }
  set_step_counters(state, timer, 1.0);
  // a slow tick would be at tick 2^32 - 2: never within a run; the last step says so
  if (f.drive->telemetry().slow_tick) state.SkipWithError("a slow tick came during the fast-only run");
}

void BM_DriveSlowPeriod(benchmark::State& state, fc::ControllerKind kind) {
  DriveFixture f(kind, fc::DriveConfig<float>{}.slow_divider);
  const std::uint32_t n = f.cfg.slow_divider;
  const LoopTimer timer;
  for (auto _ : state) {
    for (std::uint32_t i = 0; i < n; ++i) {
      f.step();
      benchmark::DoNotOptimize(f.out);
    }
  }
  set_step_counters(state, timer, static_cast<double>(n));
  // the drive starts at tick 0 and the slow loop runs on tick n - 1 of every n:
  // each iteration of n steps holds exactly one, its last (the run's last step says so)
  if (!f.drive->telemetry().slow_tick) state.SkipWithError("an iteration did not end on the slow step");
}

// The same 10 steps of the default config, each timed on its own (steady_clock,
// the vDSO's CLOCK_MONOTONIC): the slow part = the slow-tick step minus the mean
// of the 9 fast ones of the same drive, in the same state, interleaved, so the
// clock's own cost and the machine's drift cancel. The iteration's time is the
// 10 timed steps (clock reads included).
void BM_DriveSlowStep(benchmark::State& state, fc::ControllerKind kind) {
  using Clock = std::chrono::steady_clock;
  DriveFixture f(kind, fc::DriveConfig<float>{}.slow_divider);
  const std::uint32_t n = f.cfg.slow_divider;
  double slow_s = 0.0;
  double fast_s = 0.0;
  bool layout_ok = true;
  for (auto _ : state) {
    double block_s = 0.0;
    for (std::uint32_t i = 0; i < n; ++i) {
      const Clock::time_point t0 = Clock::now();
      f.step();
      benchmark::DoNotOptimize(f.out);
      const Clock::time_point t1 = Clock::now();
      const double dt = std::chrono::duration<double>(t1 - t0).count();
      block_s += dt;
      const bool last = i + 1U == n;
      (last ? slow_s : fast_s) += dt;
      layout_ok = layout_ok && f.drive->telemetry().slow_tick == last;
    }
    state.SetIterationTime(block_s);
  }
  if (!layout_ok) state.SkipWithError("the slow tick was not the last step of each block");
  const double iters = static_cast<double>(state.iterations());
  state.counters["slow_tick_step_ns"] = slow_s / iters * 1e9;
  state.counters["fast_step_timed_ns"] = fast_s / (iters * (n - 1U)) * 1e9;
  state.counters["slow_part_ns"] = (slow_s / iters - fast_s / (iters * (n - 1U))) * 1e9;
}

// Controller classes alone, at the same operating point.
struct ControllerInputs {
  ControllerInputs() : stream(fc::DriveConfig<float>{}, rl::kRatedFlow_m3_s, rl::kBusVoltage_V) {
    fc::Drive<float> d;
    rl::prepare_drive(d, cfg, stream);
    const rl::OperatingPoint& op = stream.point();
    const fc::MotorModel<float>& m = cfg.motor;
    const auto omega = static_cast<float>(op.omega_rad_s);
    in.id_A = static_cast<float>(op.id_A);
    in.iq_A = static_cast<float>(op.iq_A);
    in.mech = fc::MechanicalEstimate<float>{0.0F, omega, 0.0F, static_cast<float>(op.load_torque_Nm)};
    in.u_limit_V = static_cast<float>(op.vdc_V) * fc::Const<float>::inv_sqrt3 * cfg.limits.modulation_margin;
    in.iq_limit_A = fc::sqrt_of(cfg.limits.current_max_A * cfg.limits.current_max_A - in.id_A * in.id_A);
    vdc_V = static_cast<float>(op.vdc_V);
    // the reference window the drive's slow loop would hand over, steady at the point
    const float ts = cfg.slow_period_s();
    const fc::FlowToSpeed<float> map(cfg.pump);
    ref.configure(cfg.preview.preview_steps, static_cast<std::size_t>(fc::round_to_int(cfg.reference_lead_s / ts)),
                  fc::exp_of(-ts / cfg.shaping_time_constant_s), ts, map, cfg.preview.preview_steps);
    ref.reset(static_cast<float>(op.flow_m3_s));
    ref.window(window);
    const float we = m.pole_pairs * omega;
    ud0 = m.R_ohm * in.id_A - we * m.L_H * in.iq_A;
    uq0 = m.R_ohm * in.iq_A + we * m.L_H * in.id_A + we * m.psi_Wb;
  }
  fc::DriveConfig<float> cfg{};
  rl::SyntheticSensorStream stream;
  fc::FastInputs<float> in{};
  fc::FlowReference<float> ref{};
  fc::ReferenceWindow<float> window{};
  float vdc_V = 0.0F;
  float ud0 = 0.0F, uq0 = 0.0F;
};

void BM_PasmcFastStep(benchmark::State& state) {
  ControllerInputs x;
  fc::Pasmc<float> c;
  c.configure(x.cfg.motor, x.cfg.preview, x.cfg.pasmc, x.cfg.pwm_period_s, x.cfg.slow_divider);
  c.reset(x.in.id_A, x.in.mech.omega_rad_s, 0.0F);
  const LoopTimer timer;
  for (auto _ : state) {
    benchmark::DoNotOptimize(x.in);
    benchmark::DoNotOptimize(c.fast_step(x.in));
  }
  set_step_counters(state, timer, 1.0);
}
void BM_PasmcSlowStep(benchmark::State& state) {
  ControllerInputs x;
  fc::Pasmc<float> c;
  c.configure(x.cfg.motor, x.cfg.preview, x.cfg.pasmc, x.cfg.pwm_period_s, x.cfg.slow_divider);
  c.reset(x.in.id_A, x.in.mech.omega_rad_s, 0.0F);
  const LoopTimer timer;
  for (auto _ : state) {
    benchmark::DoNotOptimize(x.window);
    c.slow_step(x.window, x.in.id_A);
    benchmark::DoNotOptimize(c);
  }
  set_step_counters(state, timer, 1.0);
}
void BM_SmcFastStep(benchmark::State& state) {
  ControllerInputs x;
  fc::Smc<float> c;
  c.configure(x.cfg.motor, x.cfg.smc, x.cfg.pwm_period_s);
  c.reset();
  const fc::SmcReference<float> r{x.in.id_A, 0.0F, x.window.omega_rad_s[0], x.window.omega_dot_rad_s2,
                                  x.window.omega_ddot_rad_s3};
  const LoopTimer timer;
  for (auto _ : state) {
    benchmark::DoNotOptimize(x.in);
    benchmark::DoNotOptimize(c.fast_step(x.in, r));
  }
  set_step_counters(state, timer, 1.0);
}
void BM_PiFastStep(benchmark::State& state) {
  ControllerInputs x;
  fc::CascadedPi<float> c;
  c.configure(x.cfg.pi, x.cfg.pwm_period_s, x.cfg.slow_period_s());
  c.reset(x.in.iq_A, x.ud0, x.uq0);
  const LoopTimer timer;
  for (auto _ : state) {
    benchmark::DoNotOptimize(x.in);
    benchmark::DoNotOptimize(c.fast_step(x.in, x.in.id_A, x.vdc_V));
  }
  set_step_counters(state, timer, 1.0);
}
void BM_PiSlowStep(benchmark::State& state) {
  ControllerInputs x;
  fc::CascadedPi<float> c;
  c.configure(x.cfg.pi, x.cfg.pwm_period_s, x.cfg.slow_period_s());
  c.reset(x.in.iq_A, x.ud0, x.uq0);
  const LoopTimer timer;
  for (auto _ : state) {
    benchmark::DoNotOptimize(x.in);
    c.slow_step(x.window.omega_rad_s[0], x.in.mech.omega_rad_s, x.in.iq_limit_A);
    benchmark::DoNotOptimize(c);
  }
  set_step_counters(state, timer, 1.0);
}

BENCHMARK(BM_PiFastStep);
BENCHMARK(BM_PiSlowStep);
BENCHMARK(BM_SmcFastStep);
BENCHMARK(BM_PasmcFastStep);
BENCHMARK(BM_PasmcSlowStep);

// Console output as usual, plus the real time per iteration of each benchmark
// (the median when repeated) for the summary.
class SummaryReporter : public benchmark::ConsoleReporter {
 public:
  SummaryReporter() : ConsoleReporter(isatty(STDOUT_FILENO) != 0 ? OO_Defaults : OO_Tabular) {}
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      if (r.error_occurred || r.iterations == 0) continue;
      // real time per iteration, as displayed, in seconds
      const double s = r.GetAdjustedRealTime() / benchmark::GetTimeUnitMultiplier(r.time_unit);
      const std::string& name = r.run_name.function_name;  // without "/repeats:N"
      const bool median = r.run_type == Run::RT_Aggregate && r.aggregate_name == "median";
      if (r.run_type == Run::RT_Iteration) plain_[name] = s;
      if (median) median_[name] = s;
      if (r.run_type == Run::RT_Iteration || median) {
        const auto slow = r.counters.find("slow_part_ns");
        if (slow != r.counters.end()) slow_part_ns_[name] = slow->second.value;
      }
    }
    ConsoleReporter::ReportRuns(runs);
  }
  const std::map<std::string, double>& slow_part_ns() const { return slow_part_ns_; }
  std::map<std::string, double> seconds() const {
    std::map<std::string, double> t = plain_;
    for (const auto& [name, s] : median_) t[name] = s;
    return t;
  }

 private:
  std::map<std::string, double> plain_;
  std::map<std::string, double> median_;
  std::map<std::string, double> slow_part_ns_;
};

void print_summary(const std::map<std::string, double>& t, const std::map<std::string, double>& slow_part_ns) {
  const double n = static_cast<double>(fc::DriveConfig<float>{}.slow_divider);
  const auto pct = [](double ns) { return ns * 1e-9 / kPeriod_s * 100.0; };
  std::printf("\nPer-period cost of Drive<float>::step (real time; share of the %.0f us period; ns)\n",
              kPeriod_s * 1e6);
  std::printf("%-6s %10s %7s %13s %15s %15s %17s\n", "ctrl", "fast step", "% 50us", "10 steps", "slow by diff",
              "slow per-step", "fast+slow, % 50us");
  for (const char* c : {"pi", "smc", "pasmc"}) {
    const auto f = t.find(std::string("BM_DriveFast/") + c);
    const auto p = t.find(std::string("BM_DriveSlowPeriod/") + c);
    const auto s = slow_part_ns.find(std::string("BM_DriveSlowStep/") + c);
    if (f == t.end() || p == t.end()) continue;
    const double fast_ns = f->second * 1e9;
    const double diff_ns = (p->second - n * f->second) * 1e9;
    const double per_step_ns = s == slow_part_ns.end() ? diff_ns : s->second;
    std::printf("%-6s %10.1f %6.2f%% %13.1f %15.1f %15.1f %10.1f %5.2f%%\n", c, fast_ns, pct(fast_ns),
                p->second * 1e9, diff_ns, per_step_ns, fast_ns + per_step_ns, pct(fast_ns + per_step_ns));
  }
  std::printf("fast step: BM_DriveFast (no timer in the loop); 10 steps: BM_DriveSlowPeriod (9 fast + 1 slow);\n"
              "slow by diff = T(10 steps) - %.0f T(fast), two separate runs, so their noise adds;\n"
              "slow per-step = BM_DriveSlowStep: slow-tick step - mean fast step of the same drive, timed one by one;\n"
              "fast+slow = the period that carries the slow step (per-step figure)\n",
              n);
}

// The drive benchmarks are repeated and their medians taken: the slow step is a
// difference of two of them, so their run-to-run noise matters.
constexpr int kDriveRepetitions = 5;

void register_drive_benchmarks() {
  const std::pair<const char*, fc::ControllerKind> controllers[] = {
      {"pi", fc::ControllerKind::kPi}, {"smc", fc::ControllerKind::kSmc}, {"pasmc", fc::ControllerKind::kPasmc}};
  for (const auto& [name, kind] : controllers) {
    benchmark::RegisterBenchmark((std::string("BM_DriveFast/") + name).c_str(), BM_DriveFast, kind)
        ->Repetitions(kDriveRepetitions)
        ->ReportAggregatesOnly(true);
  }
  for (const auto& [name, kind] : controllers) {
    benchmark::RegisterBenchmark((std::string("BM_DriveSlowPeriod/") + name).c_str(), BM_DriveSlowPeriod, kind)
        ->Repetitions(kDriveRepetitions)
        ->ReportAggregatesOnly(true);
  }
  for (const auto& [name, kind] : controllers) {
    benchmark::RegisterBenchmark((std::string("BM_DriveSlowStep/") + name).c_str(), BM_DriveSlowStep, kind)
        ->UseManualTime()
        ->Repetitions(kDriveRepetitions)
        ->ReportAggregatesOnly(true);
  }
}

}  // namespace

int main(int argc, char** argv) {
  register_drive_benchmarks();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  SummaryReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  print_summary(reporter.seconds(), reporter.slow_part_ns());
  benchmark::Shutdown();
  return 0;
}
