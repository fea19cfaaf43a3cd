// fuelpump-plant --bus: the plant emulator as its own process on the HIL bus.
//
//   fuelpump-plant --bus BUS (--case ID | --scenario FILE) [--params FILE]
//                  [--mode lockstep|realtime] [--log FILE] [--answer-timeout-ms MS]
//
// Lockstep (default): the emulator owns simulated time. For k = 0 .. N it sends
// SensorFrame k, waits for the PwmCommand that answers k, and only then
// integrates one PWM period with those duties. Same inputs, same outputs,
// whatever the host load. A firmware that does not answer within
// --answer-timeout-ms (wall clock, default 5000) ends the run (exit 3).
// Real time: paced by CLOCK_MONOTONIC at the PWM rate; each period applies the
// newest PwmCommand received; an answer that has not arrived by the next
// deadline is a late frame (the previous duties are held), and a period that
// starts after its deadline has passed by more than one period is a missed
// deadline. Both are counted and printed, never hidden.
// --log writes the plant's side of every row (tools/hil reads it) at the end.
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

#include "fuelpump/hal/bus_factory.hpp"
#include "fuelpump/hal/plant_link.hpp"
#include "fuelpump/plant/params.hpp"
#include "fuelpump/plant/plant.hpp"
#include "fuelpump/protocol/codec.hpp"
#include "fuelpump/rt/clock.hpp"
#include "fuelpump/rt/options.hpp"
#include "fuelpump/rt/periodic.hpp"
#include "fuelpump/rt/report.hpp"
#include "fuelpump/rt/rt_thread.hpp"
#include "fuelpump/rt/system_info.hpp"
#include "plant_errors.hpp"
#include "scenario.hpp"

namespace {

namespace fp = fuelpump::plant;
namespace fh = fuelpump::hal;
namespace pr = fuelpump::protocol;
namespace fs = fuelpump::sim;

constexpr int kExitBadInput = 2;
constexpr int kExitNoAnswer = 3;

struct Row {  // the plant's side of a trace row (tools/sim/closed_loop.hpp PlantRecord)
  double t_s, flowmeter_m3_s, flow_m3_s, omega_rad_s, id_A, iq_A, ix_A, iy_A, Po_Pa, TL_Nm, Te_Nm;
};

Row row_of(const fp::Plant& p) {
  const fp::PlantOutputs o = p.outputs();
  const fp::PlantState& s = p.state();
  return {s.t_s, s.flowmeter_m3_s, o.Qout_m3_s, s.omega_m_rad_s, s.id_A, s.iq_A, s.ix_A, s.iy_A,
          o.Po_Pa, o.TL_Nm, o.Te_Nm};
}

bool write_log(const std::string& path, const std::vector<Row>& rows) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) return false;
  std::fprintf(f, "k,t_s,flowmeter_m3_s,flow_m3_s,omega_rad_s,id_A,iq_A,ix_A,iy_A,Po_Pa,TL_Nm,Te_Nm\n");
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const Row& r = rows[k];
    std::fprintf(f, "%zu,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", k, r.t_s,
                 r.flowmeter_m3_s, r.flow_m3_s, r.omega_rad_s, r.id_A, r.iq_A, r.ix_A, r.iy_A, r.Po_Pa, r.TL_Nm,
                 r.Te_Nm);
  }
  return std::fclose(f) == 0;
}

std::int64_t now_ns() { return fuelpump::rt::monotonic_ns(); }

int bad(const std::string& why) {
  std::fprintf(stderr,
               "fuelpump-plant: %s\nusage: fuelpump-plant --bus BUS (--case ID | --scenario FILE) [--params FILE]\n"
               "                      [--mode lockstep|realtime] [--log FILE] [--answer-timeout-ms MS]\n"
               "                      [--cpu N] [--priority P]\n",
               why.c_str());
  return kExitBadInput;
}

}  // namespace

int plant_bus_main(int argc, char** argv) {
  std::string bus_spec, case_id, scenario_file, params_file, log_file, mode = "lockstep";
  double answer_timeout_ms = 5000.0;
  int cpu = -1, priority = 0;
  double duration_s = -1.0, threshold_us = 0.0;
  std::string timing_json, timing_hist;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) return bad(a + " needs a value");
    const std::string v = argv[++i];
    if (a == "--bus") bus_spec = v;
    else if (a == "--case") case_id = v;
    else if (a == "--scenario") scenario_file = v;
    else if (a == "--params") params_file = v;
    else if (a == "--log") log_file = v;
    else if (a == "--mode") mode = v;
    else if (a == "--answer-timeout-ms") { if (!fuelpump::rt::parse_double(v, answer_timeout_ms)) return bad(a + ": '" + v + "' is not a number"); }
    else if (a == "--cpu" || a == "--priority") {
      long long n = 0;
      if (!fuelpump::rt::parse_int(v, n) || n < (a == "--cpu" ? -1 : 0) || n > 99) return bad(a + ": '" + v + "' is not a valid value");
      (a == "--cpu" ? cpu : priority) = static_cast<int>(n);
    }
    else if (a == "--duration-s") { if (!fuelpump::rt::parse_double(v, duration_s) || !(duration_s > 0.0)) return bad(a + ": '" + v + "' is not a positive number"); }
    else if (a == "--deadline-threshold-us") { if (!fuelpump::rt::parse_double(v, threshold_us) || threshold_us < 0.0) return bad(a + ": '" + v + "' is not a number >= 0"); }
    else if (a == "--timing-json") timing_json = v;
    else if (a == "--timing-hist") timing_hist = v;
    else return bad("unknown argument '" + a + "'");
  }
  if (bus_spec.empty()) return bad("--bus is required");
  if (case_id.empty() == scenario_file.empty()) return bad("give exactly one of --case and --scenario");
  if (mode != "lockstep" && mode != "realtime") return bad("--mode is lockstep or realtime");
  if (!(answer_timeout_ms > 0.0)) return bad("--answer-timeout-ms must be positive");

  fs::Scenario sc;
  fp::PlantParams pp;
  try {
    sc = fs::load_scenario(case_id.empty() ? scenario_file : fs::scenario_path_for_case(case_id));
    if (!params_file.empty()) pp = fp::load_plant_params(params_file, pp);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuelpump-plant: %s\n", e.what());
    return kExitBadInput;
  }
  pp = fs::apply_plant_errors(pp, sc.plant_errors);
  fp::Plant plant(pp);
  plant.reset_steady(sc.start_flow_m3_s);
  const double tf = plant.pwm_period_s();
  const auto steps = static_cast<std::uint64_t>(std::llround((duration_s > 0.0 ? duration_s : sc.duration_s) / tf));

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
  std::vector<Row> rows;
  rows.reserve(steps + 1);
  fp::InverterCommand held{};  // disabled until the firmware answers
  std::uint64_t late = 0, missed = 0, stale_answers = 0, bad_frames = 0;
  fh::CanFrame frames[32];
  const bool realtime = mode == "realtime";
  const std::int64_t period_ns = std::llround(tf * 1e9);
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
        plant.step(held);
      }
      answered = false;
      fh::CanFrame sf{};
      pr::encode(fh::to_sensor_frame(plant.sample(), static_cast<std::uint32_t>(k)), sf);
      bus.send(sf);
      rows.push_back(row_of(plant));
      ++k;
      c.stop = k > steps;
    });
    missed = stats->deadline_misses + stats->skipped_periods;
  }
  for (std::uint64_t k = 0; !realtime && k <= steps; ++k) {
    const auto counter = static_cast<std::uint32_t>(k);
    fh::CanFrame sf{};
    pr::encode(fh::to_sensor_frame(plant.sample(), counter), sf);
    if (!bus.send(sf)) {
      std::fprintf(stderr, "fuelpump-plant: send failed: %s\n", bus.last_error());
      return 1;
    }
    rows.push_back(row_of(plant));
    if (k == steps) break;
    bool answered = false;
    const std::int64_t give_up = now_ns() + static_cast<std::int64_t>(answer_timeout_ms * 1e6);
    while (!answered) {
      const std::int64_t left = give_up - now_ns();
      if (left <= 0) {
        std::fprintf(stderr, "fuelpump-plant: no answer to SensorFrame %llu within %.0f ms\n",
                     static_cast<unsigned long long>(k), answer_timeout_ms);
        if (!log_file.empty()) write_log(log_file, rows);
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
    plant.step(held);
  }
  const double wall_s = static_cast<double>(now_ns() - wall_start) * 1e-9;
  std::fprintf(stderr, "fuelpump-plant: %.3f s wall clock, %.0f periods per second (%.2fx the PWM rate)\n", wall_s,
               static_cast<double>(steps) / wall_s, static_cast<double>(steps) / wall_s * tf);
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
  if (!log_file.empty() && !write_log(log_file, rows)) {
    std::fprintf(stderr, "fuelpump-plant: cannot write %s\n", log_file.c_str());
    return 1;
  }
  return 0;
}
