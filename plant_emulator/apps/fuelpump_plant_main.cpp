// fuelpump-plant: batch replay of inverter inputs through the plant emulator.
// Usage text and file formats: plant_emulator/README.md.
#include <cstdio>
#include <exception>
#include <string>

#include "fuelpump/cli/cli.hpp"
#include "fuelpump/plant/params.hpp"
#include "fuelpump/plant/plant.hpp"
#include "fuelpump/plant/replay.hpp"

namespace {

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;   // I/O or internal failure
constexpr int kExitBadInput = 2;  // bad arguments, CSV or parameter file
// Steady start flows the pump model covers: up to 2.7x the rated 56 L/min (16 000 rpm).
constexpr double kMaxStartFlow_lpm = 150.0;

const char* const kFormats =
    "The emulator process of the HIL rig is 'fuelpump-plant --bus BUS (--case ID | --scenario FILE) ...'\n"
    "(see 'fuelpump-plant --bus x --help', plant_bus.cpp, README).\n"
    "\n"
    "--replay IN.csv: per-PWM-period inputs; header 't_s,d_a1,d_b1,d_c1,d_a2,d_b2,d_c2'\n"
    "  (duties, clamped to [0,1]) or 't_s,ud_V,uq_V,ux_V,uy_V' (voltages applied directly,\n"
    "  bypassing the inverter limit). t_s must step by one PWM period (tolerance 1 % of it).\n"
    "--out OUT.csv: 't_s,id_A,iq_A,ix_A,iy_A,omega_rad_s,theta_m_rad,flow_m3_s,Po_Pa,TL_Nm,\n"
    "  flowmeter_m3_s': initial state, then one row per input row.\n"
    "exit: 0 ok, 2 bad input (message 'file:line: ...'), 1 other failure.\n";

}  // namespace

int plant_bus_main(int argc, char** argv);  // plant_bus.cpp: the emulator process on the HIL bus

int main(int argc, char** argv) {
  using namespace fuelpump::plant;
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) == "--bus") return plant_bus_main(argc, argv);
  }
  CLI::App app{"fuelpump-plant: batch replay of inverter inputs through the plant emulator", "fuelpump-plant"};
  app.footer(kFormats);
  std::string in_path, out_path, params_path;
  double start_flow_lpm = 0.0;
  bool print_params = false;
  app.add_option("--replay", in_path, "per-PWM-period inputs (CSV)");
  app.add_option("--out", out_path, "plant states, one row per input row (CSV)");
  app.add_option("--params", params_path, "'key = value' overrides of the plant parameters");
  CLI::Option* start_flow = app.add_option("--start-flow-lpm", start_flow_lpm,
                                           "start in steady state at this flow, L/min (default: standstill)")
                                ->check(fuelpump::cli::finite_range(0.0, kMaxStartFlow_lpm));
  app.add_flag("--print-params", print_params, "print all parameters (after --params) and exit");
  if (const int rc = fuelpump::cli::parse(app, argc, argv); rc >= 0) return rc;

  try {
    ReplayOptions opt;
    if (!params_path.empty()) opt.params = load_plant_params(params_path);
    if (print_params) {
      std::fputs(format_plant_params(opt.params).c_str(), stdout);
      return kExitOk;
    }
    if (in_path.empty() || out_path.empty()) {
      std::fprintf(stderr, "fuelpump-plant: --replay and --out are required\n(run 'fuelpump-plant --help' for the usage)\n");
      return kExitBadInput;
    }
    opt.in_path = in_path;
    opt.out_path = out_path;
    if (start_flow->count() > 0) opt.start_flow_m3_s = start_flow_lpm * kM3sPerLpm;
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
