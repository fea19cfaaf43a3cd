// fuelpump-sim: the paper's cases (and users' scenario files) in one process.
//   fuelpump-sim --case {1,2.1,2.2,3} --controller {pi,smc,pasmc} [--preview-ms X]
//                [--arith float|fixed] [--csv FILE] [--json [--faults]] [--set KEY=VALUE]...
//   fuelpump-sim --scenario FILE ...
//   fuelpump-sim --table [--preview-ms X] [--arith float|fixed]
//   fuelpump-sim --list-keys
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "closed_loop.hpp"
#include "fuelpump/cli/cli.hpp"

namespace fs = fuelpump::sim;
namespace fc = fuelpump::core;

namespace {

constexpr int kExitUsage = 2;  // bad command line or bad input

const char* const kFooter =
    "Forms:\n"
    "  fuelpump-sim (--case ID | --scenario FILE) [--controller pi|smc|pasmc] [--preview-ms X]\n"
    "               [--arith float|fixed] [--csv FILE] [--json [--faults]] [--set KEY=VALUE]...\n"
    "  fuelpump-sim --table [--preview-ms X] [--arith float|fixed] [--set KEY=VALUE]...\n"
    "  fuelpump-sim --list-keys   (the --set keys with their ranges)\n";

// The firmware's preview buffer: at most 32 slow-loop periods of 0.5 ms (tools/design).
constexpr double kMaxPreviewMs = 16.0;
// The reference lead: at most kMaxLeadSteps = 16 slow-loop periods (firmware reference.hpp).
constexpr double kMaxLeadMs = 8.0;

using Setter = void (*)(fs::RunOptions&, double);

// A --set key: its physical range (both ends included; wide enough for every
// shipped scenario and test, and for gains that make the loop unstable, but
// never a value the arithmetic cannot take), whether it is an integer, and where it goes.
struct Key {
  double lo, hi;
  const char* unit;
  bool integer;
  Setter set;
};

float f32(double v) { return static_cast<float>(v); }

const std::map<std::string, Key>& keys() {
  static const std::map<std::string, Key> m = {
      {"qe1", {0.0, 1e12, "1/A^2", false, [](fs::RunOptions& o, double v) { o.design.Qe[0] = v; }}},
      {"qe2", {0.0, 1e12, "1/(rad/s)^2", false, [](fs::RunOptions& o, double v) { o.design.Qe[1] = v; }}},
      {"qz1", {0.0, 1e12, "", false, [](fs::RunOptions& o, double v) { o.design.Qz[0] = v; }}},
      {"qz2", {0.0, 1e12, "", false, [](fs::RunOptions& o, double v) { o.design.Qz[1] = v; }}},
      {"qz3", {0.0, 1e12, "", false, [](fs::RunOptions& o, double v) { o.design.Qz[2] = v; }}},
      {"r1", {1e-15, 1e9, "", false, [](fs::RunOptions& o, double v) { o.design.R[0] = v; }}},
      {"r2", {1e-15, 1e9, "", false, [](fs::RunOptions& o, double v) { o.design.R[1] = v; }}},
      {"pasmc.alpha1", {1.0, 1e5, "1/s", false, [](fs::RunOptions& o, double v) { o.drive.pasmc.alpha1 = f32(v); }}},
      {"pasmc.alpha2", {1.0, 1e5, "1/s", false, [](fs::RunOptions& o, double v) { o.drive.pasmc.alpha2 = f32(v); }}},
      {"pasmc.lambda2", {1.0, 1e9, "1/s^2", false, [](fs::RunOptions& o, double v) { o.drive.pasmc.lambda2 = f32(v); }}},
      {"pasmc.k1", {0.0, 1e5, "1/s", false, [](fs::RunOptions& o, double v) { o.drive.pasmc.k1 = f32(v); }}},
      {"pasmc.k2", {0.0, 1e5, "1/s", false, [](fs::RunOptions& o, double v) { o.drive.pasmc.k2 = f32(v); }}},
      {"pasmc.layer1_A", {0.0, 100.0, "A", false, [](fs::RunOptions& o, double v) { o.drive.pasmc.layer1_A = f32(v); }}},
      {"pasmc.layer2_rad_s2", {0.0, 1e6, "rad/s^2", false,
                               [](fs::RunOptions& o, double v) { o.drive.pasmc.layer2_rad_s2 = f32(v); }}},
      {"pasmc.em2_max", {0.0, 1000.0, "rad/s", false,
                         [](fs::RunOptions& o, double v) { o.drive.pasmc.em2_max_rad_s = f32(v); }}},
      {"pasmc.eps2_max", {0.0, 1e7, "rad/s^3", false, [](fs::RunOptions& o, double v) { o.drive.pasmc.eps2_max = f32(v); }}},
      {"pasmc.gam2_max", {0.0, 1.0, "", false, [](fs::RunOptions& o, double v) { o.drive.pasmc.gam2_max = f32(v); }}},
      {"pasmc.k_eps2", {0.0, 1e4, "", false, [](fs::RunOptions& o, double v) { o.drive.pasmc.k_eps2 = f32(v); }}},
      {"pasmc.k_gam2", {0.0, 1e-3, "", false, [](fs::RunOptions& o, double v) { o.drive.pasmc.k_gam2 = f32(v); }}},
      {"smc.layer1_A", {0.0, 100.0, "A", false, [](fs::RunOptions& o, double v) { o.drive.smc.layer1_A = f32(v); }}},
      {"smc.layer2_rad_s2", {0.0, 1e6, "rad/s^2", false,
                             [](fs::RunOptions& o, double v) { o.drive.smc.layer2_rad_s2 = f32(v); }}},
      {"pi.speed_kp", {0.0, 10.0, "A s/rad", false, [](fs::RunOptions& o, double v) { o.drive.pi.speed_kp_A_s_rad = f32(v); }}},
      {"pi.speed_ki", {0.0, 1e4, "A/rad", false, [](fs::RunOptions& o, double v) { o.drive.pi.speed_ki_A_rad = f32(v); }}},
      {"pi.current_kp_pu", {0.0, 10.0, "", false, [](fs::RunOptions& o, double v) { o.drive.pi.current_kp_pu = f32(v); }}},
      {"pi.current_ki_pu", {0.0, 1e4, "1/s", false, [](fs::RunOptions& o, double v) { o.drive.pi.current_ki_pu = f32(v); }}},
      {"lead_ms", {0.0, kMaxLeadMs, "ms", false,
                   [](fs::RunOptions& o, double v) { o.drive.reference_lead_s = f32(v * 1e-3); }}},
      // Below the PWM Nyquist rate of 10 kHz.
      {"observer_hz", {1.0, 5000.0, "Hz", false,
                       [](fs::RunOptions& o, double v) { o.drive.observer_bandwidth_hz = f32(v); }}},
      // From well below the rated 23 A to the current sensors' 500 A range.
      {"current_max_A", {10.0, 500.0, "A", false,
                         [](fs::RunOptions& o, double v) { o.drive.limits.current_max_A = f32(v); }}},
      // The application's overspeed trip (9000 rpm): lower it to see the trip, the
      // plant tops out near 7300 rpm at 270 V (README fault table).
      {"overspeed_rpm", {100.0, 20000.0, "rpm", false,
                         [](fs::RunOptions& o, double v) { o.overspeed_rad_s = fuelpump::app::rad_s_from_rpm(v); }}},
      {"fw_fraction", {0.5, 1.0, "", false,
                       [](fs::RunOptions& o, double v) { o.drive.limits.fw_voltage_fraction = f32(v); }}},
      {"fw_trim_rate", {0.0, 1e5, "A/(V s)", false,
                        [](fs::RunOptions& o, double v) { o.drive.fw.trim_rate_A_per_Vs = f32(v); }}},
      {"plant.flowmeter_tau_ms", {0.01, 1000.0, "ms", false,
                                  [](fs::RunOptions& o, double v) { o.plant.flowmeter.tau_s = v * 1e-3; }}},
      {"plant.V_outlet_cm3", {0.0, 1e6, "cm3 (0 = algebraic outlet)", false,
                              [](fs::RunOptions& o, double v) { o.plant.hydraulics.V_outlet_m3 = v * 1e-6; }}},
      // The plant's own parameters (the controller keeps its nominal model): the
      // dispersion of a robustness campaign (tools/campaign). Ranges are the plant's
      // (plant_emulator/src/params.cpp); a scenario's [plant_errors] apply on top.
      {"plant.R_ohm", {1e-4, 100.0, "ohm", false, [](fs::RunOptions& o, double v) { o.plant.motor.R_ohm = v; }}},
      {"plant.L_mH", {1e-3, 1000.0, "mH", false, [](fs::RunOptions& o, double v) { o.plant.motor.L_H = v * 1e-3; }}},
      {"plant.psi_Wb", {1e-4, 10.0, "Wb", false, [](fs::RunOptions& o, double v) { o.plant.motor.psi_Wb = v; }}},
      {"plant.J_kg_m2", {1e-7, 1e4, "kg m2", false, [](fs::RunOptions& o, double v) { o.plant.motor.J_kg_m2 = v; }}},
      {"plant.B_Nm_s", {0.0, 10.0, "N m s", false, [](fs::RunOptions& o, double v) { o.plant.motor.B_Nm_s = v; }}},
      {"plant.leak_area_mm2", {1e-6, 1e4, "mm2", false,
                               [](fs::RunOptions& o, double v) { o.plant.hydraulics.At_m2 = v * 1e-6; }}},
      {"plant.vdc_V", {1.0, 5000.0, "V", false, [](fs::RunOptions& o, double v) { o.plant.inverter.vdc_V = v; }}},
      {"plant.theta_bits", {0.0, 32.0, "bits (0 = off)", true,
                            [](fs::RunOptions& o, double v) { o.plant.sensors.theta_bits = static_cast<int>(v); }}},
  };
  return m;
}

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

// "KEY=VALUE" -> the option set; throws std::invalid_argument naming --set and the key.
void apply_set(fs::RunOptions& o, const std::string& kv) {
  const auto eq = kv.find('=');
  if (eq == std::string::npos) throw std::invalid_argument("--set takes KEY=VALUE, got '" + kv + "'");
  const std::string key = kv.substr(0, eq);
  const std::string text = kv.substr(eq + 1);
  const auto it = keys().find(key);
  if (it == keys().end()) throw std::invalid_argument("--set: unknown key '" + key + "' (see --list-keys)");
  const Key& k = it->second;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end == nullptr || *end != '\0' || errno == ERANGE || !std::isfinite(v))
    throw std::invalid_argument("--set " + key + ": '" + text + "' is not a finite number");
  if (k.integer && v != std::floor(v))
    throw std::invalid_argument("--set " + key + ": '" + text + "' is not an integer");
  if (!(v >= k.lo && v <= k.hi))
    throw std::invalid_argument("--set " + key + ": '" + text + "' is outside [" + number(k.lo) + ", " +
                                number(k.hi) + "]" + (*k.unit ? std::string(" ") + k.unit : std::string()));
  k.set(o, v);
}

std::string opt_text(const std::optional<double>& v, const char* fmt) {
  if (!v) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, *v);
  return buf;
}

void print_summary(const fs::Scenario& sc, const std::string& ctrl, double preview_ms, const fs::RunResult& r) {
  const fs::Metrics& m = r.metrics;
  std::cout << sc.name << " / " << ctrl << " / preview " << preview_ms << " ms\n"
            << "  rise time          " << opt_text(m.rise_time_s, "%.4f s") << "\n"
            << "  overshoot          " << opt_text(m.overshoot_pct, "%.3f %%") << " (ripple-free "
            << opt_text(r.ripple_free_overshoot_pct, "%.3f %%") << ")\n"
            << "  max |rel err|      " << opt_text(m.max_abs_rel_err_pct, "%.3f %%") << "\n"
            << "  mean |rel err|     " << opt_text(m.mean_abs_rel_err_pct, "%.3f %%") << "\n"
            << "  peak iq            " << opt_text(m.peak_iq_a, "%.1f A") << "\n"
            << "  peak |u_dq| demand " << opt_text(m.peak_voltage_v, "%.1f V") << " (limit "
            << opt_text(m.voltage_limit_v, "%.1f V") << ", limited "
            << opt_text(m.voltage_limited_fraction ? std::optional<double>(*m.voltage_limited_fraction * 100.0)
                                                   : std::nullopt,
                        "%.2f %%")
            << " of steps)\n"
            << "  duty clamps        " << r.duty_clamps << "\n";
}

struct PaperRow {
  const char* controller;
  double rise_s, max_pct, mean_pct;  // NaN: not given / garbled
};

int run_table(const fs::RunOptions& base) {
  const double nan = std::nan("");
  // Table 3 (Case 3); the PI entries of the max error are garbled in the OCR (NOTES.md).
  const PaperRow paper[] = {{"pi", 0.090, nan, 0.890}, {"smc", 0.023, 7.482, 2.130}, {"pasmc", 0.020, 0.567, 0.439}};
  std::printf("%-5s %-6s %9s %9s %10s %10s %9s %8s %8s   paper: %6s %7s %7s\n", "case", "ctrl", "rise_s", "overs_%",
              "max_err_%", "mean_err_%", "peak_iq_A", "peak_u_V", "limited", "rise_s", "max_%", "mean_%");
  for (const char* id : {"1", "2.1", "2.2", "3"}) {
    const fs::Scenario sc = fs::load_scenario(fs::scenario_path_for_case(id));
    for (const PaperRow& p : paper) {
      fs::RunOptions o = base;
      o.controller = fs::parse_controller(p.controller);
      const fs::RunResult r = fs::run_closed_loop(sc, o);
      const fs::Metrics& m = r.metrics;
      const bool case3 = std::string(id) == "3";
      std::printf("%-5s %-6s %9s %9s %10s %10s %9s %8s %7s%%   paper: %6s %7s %7s\n", id, p.controller,
                  opt_text(m.rise_time_s, "%.4f").c_str(), opt_text(m.overshoot_pct, "%.3f").c_str(),
                  opt_text(m.max_abs_rel_err_pct, "%.3f").c_str(), opt_text(m.mean_abs_rel_err_pct, "%.3f").c_str(),
                  opt_text(m.peak_iq_a, "%.1f").c_str(), opt_text(m.peak_voltage_v, "%.1f").c_str(),
                  opt_text(m.voltage_limited_fraction
                               ? std::optional<double>(*m.voltage_limited_fraction * 100.0)
                               : std::nullopt,
                           "%.1f")
                      .c_str(),
                  case3 ? opt_text(p.rise_s, "%.3f").c_str() : "-",
                  case3 ? (std::isnan(p.max_pct) ? "garbled" : opt_text(p.max_pct, "%.3f").c_str()) : "-",
                  case3 ? opt_text(p.mean_pct, "%.3f").c_str() : "-");
    }
  }
  std::printf("errors: flowmeter against the shaped command over each scenario's steady-state window\n");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  fs::RunOptions opt;
  CLI::App app{"fuelpump-sim: the paper's cases (and scenario files of your own) in one process", "fuelpump-sim"};
  app.footer(kFooter);
  std::string case_id, scenario_file, csv_file, controller = "pasmc", arith = "float";
  std::vector<std::string> sets;
  bool json = false, faults = false, table = false, list_keys = false;
  CLI::Option* case_opt = app.add_option("--case", case_id, "paper case 1, 2.1, 2.2 or 3 (tools/scenarios/caseID.toml)")
                              ->check(CLI::IsMember({"1", "2.1", "2.2", "3"}));
  CLI::Option* scenario_opt = app.add_option("--scenario", scenario_file, "a scenario file of your own (TOML, see tools/sim/README.md)");
  case_opt->excludes(scenario_opt);
  app.add_option("--controller", controller, "pi, smc or pasmc (default pasmc)")
      ->check(CLI::IsMember({"pi", "smc", "pasmc"}));
  app.add_option("--arith", arith, "the firmware core's arithmetic: float (float32, default) or fixed (integer step)")
      ->check(CLI::IsMember({"float", "fixed"}));
  app.add_option("--preview-ms", opt.preview_ms, "preview length l_y in ms (default 2); whole slow-loop periods")
      ->check(fuelpump::cli::finite_range(0.0, kMaxPreviewMs));
  app.add_option("--csv", csv_file, "write the trace, one row per PWM period (streamed as the run goes)");
  app.add_flag("--json", json, "print the metrics as one JSON object");
  app.add_flag("--faults", faults, "with --json: also the application's safe stops and fault flags")
      ->needs(app.get_option("--json"));
  app.add_flag("--table", table, "Table 3 comparison: every case, every controller, paper beside ours");
  app.add_option("--set", sets, "KEY=VALUE: override one parameter (see --list-keys), repeatable")
      ->take_all()
      ->expected(1)
      ->allow_extra_args(false);
  app.add_flag("--list-keys", list_keys, "list the --set keys with their ranges and exit");
  if (const int rc = fuelpump::cli::parse(app, argc, argv); rc >= 0) return rc;
  try {
    opt.controller = fs::parse_controller(controller);
    opt.arith = fs::parse_arith(arith);
    for (const std::string& kv : sets) apply_set(opt, kv);
    if (list_keys) {
      for (const auto& [name, k] : keys())
        std::cout << name << "  [" << number(k.lo) << ", " << number(k.hi) << "]" << (*k.unit ? " " : "") << k.unit
                  << "\n";
      return 0;
    }
    if (!table && case_id.empty() == scenario_file.empty())
      throw std::invalid_argument("give exactly one of --case and --scenario");
  } catch (const std::exception& e) {
    std::cerr << "fuelpump-sim: " << e.what() << "\n(run 'fuelpump-sim --help' for the usage)\n";
    return kExitUsage;
  }

  try {
    if (table) return run_table(opt);
    const std::string path = case_id.empty() ? scenario_file : fs::scenario_path_for_case(case_id);
    const fs::Scenario sc = fs::load_scenario(path);
    const std::string ctrl = fs::controller_name(opt.controller);
    std::ofstream os;
    if (!csv_file.empty()) {
      // A FIFO would block the open, a device take rows forever: a regular file (or a new one) only.
      std::error_code ec;
      const std::filesystem::file_status st = std::filesystem::status(csv_file, ec);
      if (std::filesystem::exists(st) && !std::filesystem::is_regular_file(st)) {
        std::cerr << "fuelpump-sim: --csv: '" << csv_file << "' is not a regular file\n";
        return kExitUsage;
      }
      os.open(csv_file, std::ios::binary);
      if (!os) throw std::runtime_error("cannot write " + csv_file);
      opt.trace_csv = &os;
      opt.keep_rows = false;  // streamed: memory independent of the run length
    } else {
      opt.keep_rows = false;  // the summary and --json need only the metrics
    }
    const fs::RunResult r = fs::run_closed_loop(sc, opt);
    if (!csv_file.empty()) {
      os.close();
      if (!os) throw std::runtime_error("write error on " + csv_file);
    }
    const double preview_ms = static_cast<double>(r.design.preview_steps) * static_cast<double>(opt.drive.slow_period_s()) * 1e3;
    if (json) {
      std::string line = fs::run_json(r, case_id.empty() ? sc.name : case_id, sc.name, ctrl);
      // Appended here, not in run_json: tools/hil's metrics.json (the same object,
      // bit-identical to --json) has no application counters to report.
      if (faults) {
        line.pop_back();  // the closing brace
        line += ", \"safe_stops\": " + std::to_string(r.safe_stops) + ", \"fault_flags\": " +
                std::to_string(r.fault_flags) + "}";
      }
      std::cout << line << "\n";
    } else {
      print_summary(sc, ctrl, preview_ms, r);
    }
  } catch (const fs::ScenarioError& e) {
    std::cerr << "fuelpump-sim: " << e.what() << "\n";
    return kExitUsage;
  } catch (const fs::BadRunInput& e) {
    std::cerr << "fuelpump-sim: " << e.what() << "\n";
    return kExitUsage;
  } catch (const std::exception& e) {
    std::cerr << "fuelpump-sim: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
