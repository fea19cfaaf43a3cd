// fuelpump-fadec: plays the engine controller (FCC) on the HIL bus: the fuel
// schedule of a scenario with its preview, the controller selection and the
// enable, and it listens to the telemetry.
//
//   fuelpump-fadec --bus BUS (--case ID | --scenario FILE) [--controller pi|smc|pasmc]
//                  [--preview-ms X] [--mode lockstep|realtime] [--duration-s S]
//
// Lockstep: driven by the plant's SensorFrames (simulated time). On frame 0 it
// sends DriveControl (enable, controller, lockstep) and the first FuelCommand;
// on every frame that ends a slow-loop period (k % 10 == 9) the FuelCommand
// for t_k + l_y; DriveControl again every 200 frames (10 ms). Real time: the
// same schedule on the wall clock (FuelCommand every 0.5 ms, DriveControl
// every 10 ms) for --duration-s (default the scenario's). It ends then, after
// the last SensorFrame of the scenario in lockstep, or on SIGTERM.
#include <csignal>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>

#include "fcc_link.hpp"
#include "fuelpump/hal/bus_factory.hpp"
#include "fuelpump/protocol/codec.hpp"
#include "fuelpump/protocol/e2e.hpp"
#include "fuelpump/rt/clock.hpp"
#include "fuelpump/rt/options.hpp"
#include "scenario.hpp"

namespace {

namespace fh = fuelpump::hal;
namespace pr = fuelpump::protocol;
namespace fs = fuelpump::sim;

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

std::int64_t now_ns() { return fuelpump::rt::monotonic_ns(); }

int bad(const std::string& why) {
  std::fprintf(stderr,
               "fuelpump-fadec: %s\nusage: fuelpump-fadec --bus BUS (--case ID | --scenario FILE) "
               "[--controller pi|smc|pasmc] [--preview-ms X] [--mode lockstep|realtime] [--duration-s S]\n",
               why.c_str());
  return 2;
}

constexpr std::uint32_t kPwmPerSlow = 10;       // the firmware's default schedule (2 kHz / 20 kHz)
constexpr std::uint32_t kFramesPerControl = 200;  // 10 ms at 20 kHz
constexpr double kPwmFrequency_Hz = 20000.0;
constexpr double kPwmPeriod_s = 1.0 / kPwmFrequency_Hz;

}  // namespace

int main(int argc, char** argv) {
  std::string bus_spec, case_id, scenario_file, controller = "pasmc", mode = "lockstep";
  double preview_ms = 2.0;
  double duration_s = -1.0;  // default: the scenario's
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) return bad(a + " needs a value");
    const std::string v = argv[++i];
    if (a == "--bus") bus_spec = v;
    else if (a == "--case") case_id = v;
    else if (a == "--scenario") scenario_file = v;
    else if (a == "--controller") controller = v;
    else if (a == "--preview-ms") { if (!fuelpump::rt::parse_double(v, preview_ms)) return bad(a + ": '" + v + "' is not a number"); }
    else if (a == "--mode") mode = v;
    else if (a == "--duration-s") { if (!fuelpump::rt::parse_double(v, duration_s) || !(duration_s > 0.0)) return bad(a + ": '" + v + "' is not a positive number"); }
    else return bad("unknown argument '" + a + "'");
  }
  if (bus_spec.empty()) return bad("--bus is required");
  if (case_id.empty() == scenario_file.empty()) return bad("give exactly one of --case and --scenario");
  pr::Controller ctrl{};
  if (controller == "pi") ctrl = pr::Controller::kPi;
  else if (controller == "smc") ctrl = pr::Controller::kSmc;
  else if (controller == "pasmc") ctrl = pr::Controller::kPasmc;
  else return bad("--controller is pi, smc or pasmc");
  if (mode != "lockstep" && mode != "realtime") return bad("--mode is lockstep or realtime");
  if (!(preview_ms >= 0.0)) return bad("--preview-ms must be >= 0");

  fs::Scenario sc;
  try {
    sc = fs::load_scenario(case_id.empty() ? scenario_file : fs::scenario_path_for_case(case_id));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuelpump-fadec: %s\n", e.what());
    return 2;
  }
  // The firmware's preview window is the default design's (2 ms); the horizon
  // sent is what it reads the demand for.
  const double horizon_s = std::round(preview_ms / 0.5) * 0.5e-3;

  fh::BusOptions opt;
  opt.rx_ids = {pr::kIdSensorFrame, pr::kIdTelemetryFlow, pr::kIdTelemetryCurrents, pr::kIdTelemetryStatus};
  fh::BusOpenResult opened = fh::make_bus(bus_spec, opt);
  if (!opened) {
    std::fprintf(stderr, "fuelpump-fadec: %s\n", opened.error.c_str());
    return 1;
  }
  fh::Bus& bus = *opened.bus;
  std::signal(SIGTERM, on_signal);
  std::signal(SIGINT, on_signal);

  std::uint8_t fuel_counter = 0;
  std::uint8_t control_counter = 0;
  std::uint64_t sent_fuel = 0, telemetry = 0, faults_seen = 0;
  auto send_fuel = [&](double t_s) {
    fh::CanFrame f{};
    pr::encode(fuelpump::hil::fuel_command_for(sc.flow_command_m3_s(t_s + horizon_s), horizon_s), fuel_counter, f);
    fuel_counter = pr::next_alive_counter(fuel_counter);
    bus.send(f);
    ++sent_fuel;
  };
  auto send_control = [&](bool lockstep) {
    pr::DriveControl c{};
    c.enable = true;
    c.controller = ctrl;
    c.lockstep = lockstep;
    fh::CanFrame f{};
    pr::encode(c, control_counter, f);
    control_counter = pr::next_alive_counter(control_counter);
    bus.send(f);
  };

  const bool lockstep = mode == "lockstep";
  const double run_s = duration_s > 0.0 ? duration_s : sc.duration_s + 0.05;  // real time: wall-clock run length
  const std::uint64_t frames_total = static_cast<std::uint64_t>(std::llround(sc.duration_s / kPwmPeriod_s));
  fh::CanFrame frames[32];
  const std::int64_t start = now_ns();
  std::int64_t next_fuel = start, next_control = start;
  bool started = false;
  while (g_stop == 0) {
    int timeout_us = 1000;
    if (!lockstep) {
      const std::int64_t now = now_ns();
      if (now >= next_control) {
        send_control(false);
        next_control += 10000000;
      }
      if (now >= next_fuel) {
        send_fuel(static_cast<double>(now - start) * 1e-9);
        next_fuel += 500000;
      }
      if (static_cast<double>(now - start) * 1e-9 > run_s) break;
      timeout_us = static_cast<int>(std::max<std::int64_t>(0, (next_fuel - now_ns()) / 1000));
    }
    const int n = bus.receive(frames, 32, timeout_us);
    for (int i = 0; i < n; ++i) {
      if (frames[i].id == pr::kIdSensorFrame) {
        if (!lockstep) continue;
        pr::SensorFrame s{};
        if (pr::decode(frames[i], s) != pr::RxStatus::kOk) continue;
        const std::uint32_t k = s.frame_counter;
        // the plant's own time of sample k (t = k / f_pwm), not the rounded ns stamp
        const double t_s = static_cast<double>(k) / kPwmFrequency_Hz;
        if (k == 0U) {
          if (started) std::fprintf(stderr, "fuelpump-fadec: the plant started again\n");
          started = true;
          send_control(true);
          send_fuel(t_s);
        } else if (k % kFramesPerControl == 0U) {
          send_control(true);
        }
        if (k % kPwmPerSlow == kPwmPerSlow - 1U) send_fuel(t_s);
        if (k >= frames_total) g_stop = 1;
      } else if (frames[i].id == pr::kIdTelemetryStatus) {
        pr::TelemetryStatus st{};
        if (pr::decode(frames[i], st) == pr::RxStatus::kOk) {
          ++telemetry;
          if (st.fault_flags != 0U) ++faults_seen;
        }
      } else {
        ++telemetry;
      }
    }
  }
  std::fprintf(stderr, "fuelpump-fadec: %s, %llu FuelCommands sent, %llu telemetry frames, %llu with faults\n",
               mode.c_str(), static_cast<unsigned long long>(sent_fuel), static_cast<unsigned long long>(telemetry),
               static_cast<unsigned long long>(faults_seen));
  return 0;
}
