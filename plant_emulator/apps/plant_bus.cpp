// fuelpump-plant --bus: the plant emulator as its own process on the HIL bus.
//
//   fuelpump-plant --bus BUS (--case ID | --scenario FILE) [--params FILE]
//                  [--mode lockstep|realtime] [--log FILE] [--answer-timeout-ms MS]
//
// Lockstep (default): the emulator owns simulated time. For k = 0 .. N it sends
// SensorFrame k, waits for the PwmCommand that answers k, and only then
// integrates one PWM period with those duties (the answer to the last frame,
// N, is waited for and not applied: the firmware has stepped every frame when
// the plant ends). Same inputs, same outputs,
// whatever the host load. A firmware that does not answer within
// --answer-timeout-ms (wall clock, default 5000) ends the run (exit 3).
// Real time: paced by CLOCK_MONOTONIC at the PWM rate; each period applies the
// newest PwmCommand received; an answer that has not arrived by the next
// deadline is a late frame (the previous duties are held), and a period that
// starts after its deadline has passed by more than one period is a missed
// deadline. Both are counted and printed, never hidden.
// --log writes the plant's side of every row (tools/hil reads it), streamed as
// the run goes (rig::PlantLogWriter: a fixed buffer), so nothing is left to
// write after the last SensorFrame and memory does not grow with the run.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <ctime>
#include <string>
#include <vector>

#include "fuelpump/cli/cli.hpp"
#include "fuelpump/hal/bus_factory.hpp"
#include "fuelpump/hal/plant_link.hpp"
#include "fuelpump/plant/fault_injection.hpp"
#include "fuelpump/plant/params.hpp"
#include "fuelpump/plant/plant.hpp"
#include "fuelpump/rig/plant_errors.hpp"
#include "fuelpump/rig/plant_record.hpp"
#include "fuelpump/rig/scenario.hpp"
#include "fuelpump/protocol/codec.hpp"
#include "fuelpump/rt/clock.hpp"
#include "fuelpump/rt/periodic.hpp"
#include "fuelpump/rt/report.hpp"
#include "fuelpump/rt/rt_thread.hpp"
#include "fuelpump/rt/system_info.hpp"

namespace {

namespace fp = fuelpump::plant;
namespace fh = fuelpump::hal;
namespace pr = fuelpump::protocol;
namespace rig = fuelpump::rig;

constexpr int kExitBadInput = 2;
constexpr int kExitNoAnswer = 3;

std::int64_t now_ns() { return fuelpump::rt::monotonic_ns(); }

// Longest run: 1.2e7 periods, the firmware's step log limit (fuelpump-fw --max-steps); the
// log streams, so this bounds the disk (about 2.8 GB of plant.csv), not the memory.
constexpr double kMaxDuration_s = 600.0;
constexpr double kMaxAnswerTimeout_ms = 3.6e6;       // one hour
constexpr double kMaxDeadlineThreshold_us = 1.0e6;   // one second

int bad(const std::string& why) {
  std::fprintf(stderr, "fuelpump-plant: %s\n(run 'fuelpump-plant --bus x --help' for the usage)\n", why.c_str());
  return kExitBadInput;
}

}  // namespace

int plant_bus_main(int argc, char** argv) {
  CLI::App app{"fuelpump-plant --bus: the plant emulator as its own process on the HIL bus", "fuelpump-plant"};
  std::string bus_spec, case_id, scenario_file, params_file, log_file, mode = "lockstep";
  double answer_timeout_ms = 5000.0;
  int cpu = -1, priority = 0;
  double duration_s = 0.0, threshold_us = 0.0, hybrid_spin_us = 0.0;
  std::string timing_json, timing_hist;
  app.add_option("--bus", bus_spec, "the bus: socketcan:IFACE or udp:HOST:PORT:PEER,PEER")->required();
  CLI::Option* case_opt = app.add_option("--case", case_id, "paper case 1, 2.1, 2.2 or 3");
  CLI::Option* scenario_opt = app.add_option("--scenario", scenario_file, "a scenario file (TOML)");
  case_opt->excludes(scenario_opt);
  app.add_option("--params", params_file, "'key = value' overrides of the plant parameters");
  app.add_option("--mode", mode, "lockstep (default) or realtime")
      ->check(CLI::IsMember({"lockstep", "realtime"}));
  app.add_option("--log", log_file, "write the plant's side of every row (CSV, streamed)");
  app.add_option("--answer-timeout-ms", answer_timeout_ms, "lockstep: wall-clock wait for each answer (default 5000)")
      ->check(fuelpump::cli::finite_range(1e-3, kMaxAnswerTimeout_ms));
  app.add_option("--cpu", cpu, "pin to this CPU (-1: no pinning)")->check(CLI::Range(-1, 99));
  app.add_option("--priority", priority, "SCHED_FIFO priority (0: normal scheduling)")->check(CLI::Range(0, 99));
  CLI::Option* duration_opt = app.add_option("--duration-s", duration_s, "run this long instead of the scenario's")
                                  ->check(fuelpump::cli::finite_range(1e-4, kMaxDuration_s));
  app.add_option("--deadline-threshold-us", threshold_us, "real time: lateness counted as a missed deadline")
      ->check(fuelpump::cli::finite_range(0.0, kMaxDeadlineThreshold_us));
  app.add_option("--hybrid-spin-us", hybrid_spin_us,
                 "real time: sleep until this long before each period, spin the rest (hal/rt hybrid; default 0: sleep)")
      ->check(fuelpump::cli::finite_range(0.0, 1000.0));
  app.add_option("--timing-json", timing_json, "real time: the loop's timing report (JSON)");
  app.add_option("--timing-hist", timing_hist, "real time: the lateness histogram (CSV)");
  if (const int rc = fuelpump::cli::parse(app, argc, argv); rc >= 0) return rc;
  if (case_id.empty() == scenario_file.empty()) return bad("give exactly one of --case and --scenario");

  rig::Scenario sc;
  fp::PlantParams pp;
  try {
    sc = rig::load_scenario(case_id.empty() ? scenario_file : rig::scenario_path_for_case(case_id));
    if (!params_file.empty()) pp = fp::load_plant_params(params_file, pp);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuelpump-plant: %s\n", e.what());
    return kExitBadInput;
  }
  pp = rig::apply_plant_errors(pp, sc.plant_errors);
  std::unique_ptr<fp::Plant> plant_ptr;
  try {
    plant_ptr = std::make_unique<fp::Plant>(pp);
    plant_ptr->reset_steady(sc.start_flow_m3_s);
  } catch (const std::exception& e) {  // the scenario's errors or start flow out of the plant's range
    std::fprintf(stderr, "fuelpump-plant: %s: %s\n", sc.source_path.c_str(), e.what());
    return kExitBadInput;
  }
  fp::Plant& plant = *plant_ptr;
  fp::FaultInjector injector(sc.faults);  // the scenario's [[faults]], as in fuelpump-sim
  const double tf = plant.pwm_period_s();
  const double run_s = duration_opt->count() > 0 ? duration_s : sc.duration_s;
  const auto steps = static_cast<std::uint64_t>(std::llround(run_s / tf));

  fh::BusOptions opt;
  opt.rx_ids.assign(std::begin(pr::kPlantRxIds), std::end(pr::kPlantRxIds));
  fh::BusOpenResult opened = fh::make_bus(bus_spec, opt);
  if (!opened) {
    std::fprintf(stderr, "fuelpump-plant: %s\n", opened.error.c_str());
    return 1;
  }
  fh::Bus& bus = *opened.bus;
  fuelpump::rt::RtSetupResult rts{};
  if (cpu >= 0 || priority > 0) rts = fuelpump::rt::setup_process_thread("fuelpump-plant", cpu, priority);
  std::unique_ptr<rig::PlantLogWriter> rows;
  if (!log_file.empty()) {
    rows = rig::open_plant_log(log_file);
    if (!rows) {
      std::fprintf(stderr, "fuelpump-plant: cannot write %s\n", log_file.c_str());
      return 1;
    }
  }
  const bool keep_rows = static_cast<bool>(rows);
  std::string diverged;  // PlantStateError text: the run stops, exit 2
  const auto step_plant = [&](const fp::InverterCommand& c) {
    try {
      plant.step(c);
      return true;
    } catch (const fp::PlantStateError& e) {
      diverged = e.what();
      return false;
    }
  };
  fp::InverterCommand held{};  // disabled until the firmware answers
  std::uint64_t late = 0, missed = 0, stale_answers = 0, bad_frames = 0;
  fh::CanFrame frames[32];
  const bool realtime = mode == "realtime";
  const std::int64_t period_ns = std::llround(tf * 1e9);
  if (static_cast<double>(period_ns) <= hybrid_spin_us * 1e3) {
    std::fprintf(stderr, "fuelpump-plant: --hybrid-spin-us %g must be shorter than the PWM period (%g us)\n",
                 hybrid_spin_us, static_cast<double>(period_ns) * 1e-3);
    return 2;
  }
  const std::int64_t wall_start = now_ns();

  std::unique_ptr<fuelpump::rt::LoopStats> stats;
  fuelpump::rt::PeriodicConfig pc;
  if (realtime) {
    // The rig's time base: hal/rt's periodic loop on absolute deadlines. Each cycle takes
    // the answers that arrived during the last period (the newest wins; an answer to the
    // last frame missing is a late answer, and the previous duties are held), integrates
    // that period, and sends the next SensorFrame.
    stats = std::make_unique<fuelpump::rt::LoopStats>();
    pc.period_ns = period_ns;
    pc.periods = steps + 1;
    pc.deadline_threshold_ns = static_cast<std::int64_t>(threshold_us * 1e3);
    pc.spin_margin_ns = static_cast<std::int64_t>(hybrid_spin_us * 1e3);
    std::uint64_t k = 0;
    bool answered = false;
    fuelpump::rt::run_periodic(pc, *stats, [&](fuelpump::rt::StepContext& c) {
      int n = 0;
      while ((n = bus.receive(frames, 32, 0)) > 0) {
        for (int i = 0; i < n; ++i) {
          pr::PwmCommand p{};
          if (pr::decode(frames[i], p) != pr::RxStatus::kOk) {
            ++bad_frames;
            continue;
          }
          fh::to_inverter_command(p, held);
          answered = answered || (k > 0 && p.sensor_counter == static_cast<std::uint32_t>(k - 1));
        }
      }
      if (k > 0) {
        if (!answered) ++late;
        if (!step_plant(held)) {
          c.stop = true;
          return;
        }
      }
      answered = false;
      fh::CanFrame sf{};
      injector.apply(plant);
      pr::encode(fh::to_sensor_frame(injector.sample(plant), static_cast<std::uint32_t>(k)), sf);
      bus.send(sf);
      if (keep_rows) rows->write(rig::plant_record(plant));
      ++k;
      c.stop = k > steps;
    });
    missed = stats->deadline_misses + stats->skipped_periods;
  }
  for (std::uint64_t k = 0; !realtime && k <= steps; ++k) {
    const auto counter = static_cast<std::uint32_t>(k);
    fh::CanFrame sf{};
    injector.apply(plant);
    pr::encode(fh::to_sensor_frame(injector.sample(plant), counter), sf);
    if (!bus.send(sf)) {
      std::fprintf(stderr, "fuelpump-plant: send failed: %s\n", bus.last_error());
      return 1;
    }
    if (keep_rows) rows->write(rig::plant_record(plant));
    // The last SensorFrame is answered too (and the answer not applied): the run ends
    // when the firmware has stepped every frame, so a launcher that stops it then
    // loses none of its steps (tools/hil signals the firmware once this process ends).
    bool answered = false;
    const std::int64_t give_up = now_ns() + static_cast<std::int64_t>(answer_timeout_ms * 1e6);
    while (!answered) {
      const std::int64_t left = give_up - now_ns();
      if (left <= 0) {
        std::fprintf(stderr, "fuelpump-plant: no answer to SensorFrame %llu within %.0f ms\n",
                     static_cast<unsigned long long>(k), answer_timeout_ms);
        if (rows) (void)rows->close();
        return kExitNoAnswer;
      }
      const int n = bus.receive(frames, 32, static_cast<int>(std::min<std::int64_t>(left / 1000, 100000)));
      for (int i = 0; i < n; ++i) {
        pr::PwmCommand p{};
        if (pr::decode(frames[i], p) != pr::RxStatus::kOk) {
          ++bad_frames;
        } else if (p.sensor_counter != counter) {
          ++stale_answers;  // an answer to another frame is never applied
        } else {
          fh::to_inverter_command(p, held);
          answered = true;
        }
      }
    }
    if (k == steps) break;
    if (!step_plant(held)) break;
  }
  if (!diverged.empty()) {
    std::fprintf(stderr, "fuelpump-plant: %s\n", diverged.c_str());
    if (rows) (void)rows->close();
    return kExitBadInput;
  }
  const double wall_s = static_cast<double>(now_ns() - wall_start) * 1e-9;
  std::fprintf(stderr, "fuelpump-plant: %.3f s wall clock, %.0f periods per second (%.2fx the PWM rate)\n", wall_s,
               static_cast<double>(steps) / wall_s, static_cast<double>(steps) / wall_s * tf);
  std::fprintf(stderr, "fuelpump-plant: %s\n", fh::bus_stats_line(bus).c_str());  // dropped datagrams, per reason
  if (stats) {
    const auto us = [&](const fuelpump::rt::Histogram& h, double q) { return static_cast<double>(h.percentile_ns(q)) * 1e-3; };
    std::fprintf(stderr, "fuelpump-plant: period start lateness p50 %.1f us, p99 %.1f us, p99.9 %.1f us, max %.1f us\n",
                 us(stats->latency, 0.5), us(stats->latency, 0.99), us(stats->latency, 0.999),
                 static_cast<double>(stats->latency.max_ns()) * 1e-3);
    fuelpump::rt::ReportContext ctx{"fuelpump-plant (HIL real time)", fuelpump::rt::read_system_info(), rts, pc, 0,
                                    {{"late_answers", std::to_string(late)}, {"bad_frames", std::to_string(bad_frames)}}};
    if (!timing_json.empty()) {
      std::ofstream js(timing_json);
      fuelpump::rt::write_json_report(js, ctx, *stats);
    }
    if (!timing_hist.empty()) {
      std::ofstream hs(timing_hist);
      fuelpump::rt::write_histogram_csv(hs, *stats);
    }
  }
  std::fprintf(stderr,
               "fuelpump-plant: %s, %llu periods, %llu late answers, %llu missed deadlines, %llu answers to other "
               "frames, %llu bad frames, %llu duty clamps\n",
               mode.c_str(), static_cast<unsigned long long>(steps), static_cast<unsigned long long>(late),
               static_cast<unsigned long long>(missed), static_cast<unsigned long long>(stale_answers),
               static_cast<unsigned long long>(bad_frames),
               static_cast<unsigned long long>(plant.counters().duty_clamps));
  if (rows && !rows->close()) {
    std::fprintf(stderr, "fuelpump-plant: cannot write %s\n", log_file.c_str());
    return 1;
  }
  return 0;
}
