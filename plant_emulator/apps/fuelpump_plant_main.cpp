// fuelpump-plant: batch replay of inverter inputs through the plant emulator.
// Usage text and file formats: plant_emulator/README.md.
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <optional>
#include <string>

#include "fuelpump/plant/params.hpp"
#include "fuelpump/plant/replay.hpp"

namespace {

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;   // I/O or internal failure
constexpr int kExitBadInput = 2;  // bad arguments, CSV or parameter file

const char* const kUsage =
    "usage: fuelpump-plant --replay IN.csv --out OUT.csv [--params FILE] [--start-flow-lpm X]\n"
    "       fuelpump-plant --bus BUS (--case ID | --scenario FILE) [--mode lockstep|realtime] ...\n"
    "                      (the emulator process of the HIL rig: see plant_bus.cpp, README)\n"
    "\n"
    "  --replay IN.csv       per-PWM-period inputs; header 't_s,d_a1,d_b1,d_c1,d_a2,d_b2,d_c2'\n"
    "                        (duties, clamped to [0,1]) or 't_s,ud_V,uq_V,ux_V,uy_V' (voltages\n"
    "                        applied directly, bypassing the inverter limit). t_s must step by\n"
    "                        one PWM period (tolerance 1 % of the period).\n"
    "  --out OUT.csv         't_s,id_A,iq_A,ix_A,iy_A,omega_rad_s,theta_m_rad,flow_m3_s,Po_Pa,\n"
    "                        TL_Nm,flowmeter_m3_s': initial state, then one row per input row.\n"
    "  --params FILE         'key = value' overrides of the plant parameters.\n"
    "  --start-flow-lpm X    start in steady state at X L/min (default: standstill).\n"
    "  --print-params        print all parameters (after --params) and exit.\n"
    "exit: 0 ok, 2 bad input (message 'file:line: ...'), 1 other failure.\n";

int usage_error(const std::string& what) {
  std::fprintf(stderr, "fuelpump-plant: %s\n\n%s", what.c_str(), kUsage);
  return kExitBadInput;
}

}  // namespace

int plant_bus_main(int argc, char** argv);  // plant_bus.cpp: the emulator process on the HIL bus

int main(int argc, char** argv) {
  using namespace fuelpump::plant;
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) == "--bus") return plant_bus_main(argc, argv);
  }
  std::string in_path, out_path, params_path;
  std::optional<double> start_flow_lpm;
  bool print_params = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::fputs(kUsage, stdout);
      return kExitOk;
    } else if (a == "--replay" || a == "--out" || a == "--params" || a == "--start-flow-lpm") {
      if (i + 1 >= argc) return usage_error(a + " needs a value");
      const char* v = argv[++i];
      if (a == "--replay") in_path = v;
      if (a == "--out") out_path = v;
      if (a == "--params") params_path = v;
      if (a == "--start-flow-lpm") {
        errno = 0;
        char* end = nullptr;
        const double x = std::strtod(v, &end);
        if (end == v || *end != '\0' || errno == ERANGE || !std::isfinite(x))
          return usage_error(std::string("--start-flow-lpm: '") + v + "' is not a number");
        start_flow_lpm = x;
      }
    } else if (a == "--print-params") {
      print_params = true;
    } else {
      return usage_error("unknown argument '" + a + "'");
    }
  }

  try {
    ReplayOptions opt;
    if (!params_path.empty()) opt.params = load_plant_params(params_path);
    if (print_params) {
      std::fputs(format_plant_params(opt.params).c_str(), stdout);
      return kExitOk;
    }
    if (in_path.empty() || out_path.empty()) return usage_error("--replay and --out are required");
    opt.in_path = in_path;
    opt.out_path = out_path;
    if (start_flow_lpm) opt.start_flow_m3_s = *start_flow_lpm * kM3sPerLpm;
    const ReplayResult r = run_replay(opt);
    std::fprintf(stderr, "fuelpump-plant: %zu rows, %zu duty clamps -> %s\n", r.rows, r.duty_clamps,
                 out_path.c_str());
    return kExitOk;
  } catch (const ParamsError& e) {
    std::fprintf(stderr, "fuelpump-plant: %s\n", e.what());
    return kExitBadInput;
  } catch (const InputError& e) {
    std::fprintf(stderr, "fuelpump-plant: %s\n", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuelpump-plant: %s\n", e.what());
    return kExitFailure;
  }
}
