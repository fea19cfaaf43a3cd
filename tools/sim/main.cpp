// fuelpump-sim: the paper's cases (and users' scenario files) in one process.
//   fuelpump-sim --case {1,2.1,2.2,3} --controller {pi,smc,pasmc} [--preview-ms X]
//                [--csv FILE] [--json] [--set KEY=VALUE]...
//   fuelpump-sim --scenario FILE ...
//   fuelpump-sim --table [--preview-ms X]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "closed_loop.hpp"

namespace fs = fuelpump::sim;
namespace fc = fuelpump::core;

namespace {

constexpr int kExitUsage = 2;

const char* const kUsage =
    "usage: fuelpump-sim (--case ID | --scenario FILE) [--controller pi|smc|pasmc]\n"
    "                    [--preview-ms X] [--csv FILE] [--json] [--set KEY=VALUE]...\n"
    "       fuelpump-sim --table [--preview-ms X] [--set KEY=VALUE]...\n"
    "       fuelpump-sim --list-keys\n"
    "  --case ID        paper case 1, 2.1, 2.2 or 3 (tools/scenarios/caseID.toml)\n"
    "  --scenario FILE  a scenario file of your own (TOML, see tools/sim/README.md)\n"
    "  --controller C   pi, smc or pasmc (default pasmc)\n"
    "  --preview-ms X   preview length l_y in ms (default 2); whole slow-loop periods\n"
    "  --csv FILE       write the trace, one row per PWM period\n"
    "  --json           print the metrics as one JSON object\n"
    "  --table          Table 3 comparison: every case, every controller, paper beside ours\n"
    "  --set KEY=VALUE  override one parameter (see --list-keys), repeatable\n";

double parse_number(const std::string& key, const std::string& text) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end == nullptr || *end != '\0' || !std::isfinite(v)) {
    throw std::invalid_argument("--set " + key + ": '" + text + "' is not a finite number");
  }
  return v;
}

using Setter = std::function<void(fs::RunOptions&, double)>;

const std::map<std::string, Setter>& setters() {
  static const std::map<std::string, Setter> m = {
      {"qe1", [](fs::RunOptions& o, double v) { o.design.Qe[0] = v; }},
      {"qe2", [](fs::RunOptions& o, double v) { o.design.Qe[1] = v; }},
      {"qz1", [](fs::RunOptions& o, double v) { o.design.Qz[0] = v; }},
      {"qz2", [](fs::RunOptions& o, double v) { o.design.Qz[1] = v; }},
      {"qz3", [](fs::RunOptions& o, double v) { o.design.Qz[2] = v; }},
      {"r1", [](fs::RunOptions& o, double v) { o.design.R[0] = v; }},
      {"r2", [](fs::RunOptions& o, double v) { o.design.R[1] = v; }},
      {"pasmc.alpha1", [](fs::RunOptions& o, double v) { o.drive.pasmc.alpha1 = static_cast<float>(v); }},
      {"pasmc.alpha2", [](fs::RunOptions& o, double v) { o.drive.pasmc.alpha2 = static_cast<float>(v); }},
      {"pasmc.lambda2", [](fs::RunOptions& o, double v) { o.drive.pasmc.lambda2 = static_cast<float>(v); }},
      {"pasmc.k1", [](fs::RunOptions& o, double v) { o.drive.pasmc.k1 = static_cast<float>(v); }},
      {"pasmc.k2", [](fs::RunOptions& o, double v) { o.drive.pasmc.k2 = static_cast<float>(v); }},
      {"pasmc.layer1_A", [](fs::RunOptions& o, double v) { o.drive.pasmc.layer1_A = static_cast<float>(v); }},
      {"pasmc.layer2_rad_s2", [](fs::RunOptions& o, double v) { o.drive.pasmc.layer2_rad_s2 = static_cast<float>(v); }},
      {"pasmc.em2_max", [](fs::RunOptions& o, double v) { o.drive.pasmc.em2_max_rad_s = static_cast<float>(v); }},
      {"pasmc.eps2_max", [](fs::RunOptions& o, double v) { o.drive.pasmc.eps2_max = static_cast<float>(v); }},
      {"pasmc.gam2_max", [](fs::RunOptions& o, double v) { o.drive.pasmc.gam2_max = static_cast<float>(v); }},
      {"pasmc.k_eps2", [](fs::RunOptions& o, double v) { o.drive.pasmc.k_eps2 = static_cast<float>(v); }},
      {"pasmc.k_gam2", [](fs::RunOptions& o, double v) { o.drive.pasmc.k_gam2 = static_cast<float>(v); }},
      {"smc.layer1_A", [](fs::RunOptions& o, double v) { o.drive.smc.layer1_A = static_cast<float>(v); }},
      {"smc.layer2_rad_s2", [](fs::RunOptions& o, double v) { o.drive.smc.layer2_rad_s2 = static_cast<float>(v); }},
      {"pi.speed_kp", [](fs::RunOptions& o, double v) { o.drive.pi.speed_kp_A_s_rad = static_cast<float>(v); }},
      {"pi.speed_ki", [](fs::RunOptions& o, double v) { o.drive.pi.speed_ki_A_rad = static_cast<float>(v); }},
      {"pi.current_kp_pu", [](fs::RunOptions& o, double v) { o.drive.pi.current_kp_pu = static_cast<float>(v); }},
      {"pi.current_ki_pu", [](fs::RunOptions& o, double v) { o.drive.pi.current_ki_pu = static_cast<float>(v); }},
      {"lead_ms", [](fs::RunOptions& o, double v) { o.drive.reference_lead_s = static_cast<float>(v * 1e-3); }},
      {"observer_hz", [](fs::RunOptions& o, double v) { o.drive.observer_bandwidth_hz = static_cast<float>(v); }},
      {"current_max_A", [](fs::RunOptions& o, double v) { o.drive.limits.current_max_A = static_cast<float>(v); }},
      {"fw_fraction", [](fs::RunOptions& o, double v) { o.drive.limits.fw_voltage_fraction = static_cast<float>(v); }},
      {"fw_trim_rate", [](fs::RunOptions& o, double v) { o.drive.fw.trim_rate_A_per_Vs = static_cast<float>(v); }},
      {"plant.flowmeter_tau_ms", [](fs::RunOptions& o, double v) { o.plant.flowmeter.tau_s = v * 1e-3; }},
      {"plant.V_outlet_cm3", [](fs::RunOptions& o, double v) { o.plant.hydraulics.V_outlet_m3 = v * 1e-6; }},
      {"plant.theta_bits", [](fs::RunOptions& o, double v) { o.plant.sensors.theta_bits = static_cast<int>(v); }},
  };
  return m;
}

void apply_set(fs::RunOptions& o, const std::string& kv) {
  const auto eq = kv.find('=');
  if (eq == std::string::npos) throw std::invalid_argument("--set takes KEY=VALUE, got '" + kv + "'");
  const std::string key = kv.substr(0, eq);
  const auto it = setters().find(key);
  if (it == setters().end()) throw std::invalid_argument("--set: unknown key '" + key + "' (see --list-keys)");
  it->second(o, parse_number(key, kv.substr(eq + 1)));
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
  std::string case_id;
  std::string scenario_file;
  std::string csv_file;
  bool json = false;
  bool table = false;
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      auto value = [&](const char* name) -> std::string {
        if (i + 1 >= argc) throw std::invalid_argument(std::string(name) + " needs a value");
        return argv[++i];
      };
      if (a == "--case") {
        case_id = value("--case");
      } else if (a == "--scenario") {
        scenario_file = value("--scenario");
      } else if (a == "--controller") {
        opt.controller = fs::parse_controller(value("--controller"));
      } else if (a == "--preview-ms") {
        opt.preview_ms = parse_number("--preview-ms", value("--preview-ms"));
        if (opt.preview_ms < 0.0) throw std::invalid_argument("--preview-ms must be >= 0");
      } else if (a == "--csv") {
        csv_file = value("--csv");
      } else if (a == "--json") {
        json = true;
      } else if (a == "--table") {
        table = true;
      } else if (a == "--set") {
        apply_set(opt, value("--set"));
      } else if (a == "--list-keys") {
        for (const auto& kv : setters()) std::cout << kv.first << "\n";
        return 0;
      } else if (a == "--help" || a == "-h") {
        std::cout << kUsage;
        return 0;
      } else {
        throw std::invalid_argument("unknown argument '" + a + "'");
      }
    }
    if (table) return run_table(opt);
    if (case_id.empty() == scenario_file.empty()) {
      throw std::invalid_argument("give exactly one of --case and --scenario");
    }
  } catch (const std::exception& e) {
    std::cerr << "fuelpump-sim: " << e.what() << "\n" << kUsage;
    return kExitUsage;
  }

  try {
    const std::string path = case_id.empty() ? scenario_file : fs::scenario_path_for_case(case_id);
    const fs::Scenario sc = fs::load_scenario(path);
    const fs::RunResult r = fs::run_closed_loop(sc, opt);
    const std::string ctrl = fs::controller_name(opt.controller);
    const double preview_ms = static_cast<double>(r.design.preview_steps) * static_cast<double>(opt.drive.slow_period_s()) * 1e3;
    if (!csv_file.empty()) {
      std::ofstream os(csv_file);
      if (!os) throw std::runtime_error("cannot write " + csv_file);
      fs::write_trace_csv(os, r, ctrl);
    }
    if (json) {
      std::cout << fs::run_json(r, case_id.empty() ? sc.name : case_id, sc.name, ctrl) << "\n";
    } else {
      print_summary(sc, ctrl, preview_ms, r);
    }
  } catch (const fs::ScenarioError& e) {
    std::cerr << "fuelpump-sim: " << e.what() << "\n";
    return kExitUsage;
  } catch (const std::exception& e) {
    std::cerr << "fuelpump-sim: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
