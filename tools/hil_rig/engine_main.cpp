// fuelpump-engine: plays the engine controller on the HIL bus: the fuel
// schedule of a scenario with its preview, the controller selection and the
// enable, and it listens to the telemetry.
//
//   fuelpump-engine --bus BUS (--case ID | --scenario FILE) [--controller pi|smc|pasmc]
//                   [--preview-ms X] [--mode lockstep|realtime] [--duration-s S]
//                   [--cpu N] [--priority P]
//
// --cpu/--priority: pinned, SCHED_FIFO (tools/hil puts it beside the firmware in a
// lockstep run at a priority: while the firmware spins for a frame it yields the
// core to this process, which needs it for a few microseconds per period).
//
// Lockstep: driven by the plant's SensorFrames (simulated time). On frame 0 it
// sends DriveControl (enable, controller, lockstep) and the first FuelCommand;
// the FuelCommand for t_k + l_y of each frame that ends a slow-loop period
// (k % 10 == 9) goes out ahead, on frame k - 8 (k % 10 == 1), so this process is
// not on the plant-firmware round trip of that period; DriveControl again every
// 200 frames (10 ms). It ends after the
// SensorFrame of --duration-s (default the scenario's; or at the last frame it is
// sent before that: on UDP the kernel passes it only frames k % 10 = 0 and 1), or on SIGTERM.
// Real time: the same schedule on the wall clock (FuelCommand every 0.5 ms,
// DriveControl every 10 ms). The schedule's clock starts at the plant's first
// SensorFrame (until then it sends the demand of t = 0, so the firmware is
// ready when the plant starts), and it ends --duration-s (default the
// scenario's + 50 ms) after that, or on SIGTERM.
// A demand the FuelCommand cannot carry (flow outside the DBC's FlowDemand range)
// stops it with exit status 4: the codec would clamp it silently on the bus.
#include <csignal>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>

#include "engine_link.hpp"
#include "fuelpump/cli/cli.hpp"
#include "fuelpump/hal/bus_factory.hpp"
#include "fuelpump/protocol/codec.hpp"
#include "fuelpump/protocol/e2e.hpp"
#include "fuelpump/rt/clock.hpp"
#include "fuelpump/rt/rt_thread.hpp"
#include "fuelpump/rig/scenario.hpp"

namespace {

namespace fh = fuelpump::hal;
namespace pr = fuelpump::protocol;
namespace rig = fuelpump::rig;

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

std::int64_t now_ns() { return fuelpump::rt::monotonic_ns(); }

constexpr int kExitBadSchedule = 4;  // a demand the FuelCommand cannot carry

constexpr std::uint32_t kPwmPerSlow = 10;       // the firmware's default schedule (2 kHz / 20 kHz)
constexpr std::uint32_t kFramesPerControl = 200;  // 10 ms at 20 kHz
constexpr double kPwmFrequency_Hz = 20000.0;
constexpr double kPwmPeriod_s = 1.0 / kPwmFrequency_Hz;

}  // namespace

int main(int argc, char** argv) {
  std::string bus_spec, case_id, scenario_file, controller = "pasmc", mode = "lockstep";
  double preview_ms = 2.0;
  double duration_s = -1.0;  // default: the scenario's
  int cpu = -1, priority = 0;
  CLI::App app{"The engine controller on the HIL bus: fuel schedule, controller, enable", "fuelpump-engine"};
  app.add_option("--bus", bus_spec, "bus: socketcan:IFACE or udp:HOST:PORT:PEER[,PEER]")->required();
  auto* case_opt = app.add_option("--case", case_id, "paper case (1, 2.1, 2.2, 3)");
  auto* scen_opt = app.add_option("--scenario", scenario_file, "scenario file (TOML)")->excludes(case_opt);
  case_opt->excludes(scen_opt);
  app.add_option("--controller", controller, "controller")->check(CLI::IsMember({"pi", "smc", "pasmc"}));
  // The FuelCommand's horizon field carries 0-100 ms.
  app.add_option("--preview-ms", preview_ms, "preview horizon l_y in ms (whole 0.5 ms periods)")
      ->check(fuelpump::cli::finite_range(0.0, 100.0));
  app.add_option("--mode", mode, "lockstep or realtime")->check(CLI::IsMember({"lockstep", "realtime"}));
  app.add_option("--duration-s", duration_s, "run length in s (default: the scenario's)")
      ->check(fuelpump::cli::finite_range(0.0, 1e6))
      ->check(CLI::PositiveNumber);
  app.add_option("--cpu", cpu, "pin to CPU N (default -1: not pinned)")->check(CLI::Range(-1, 4095));
  app.add_option("--priority", priority, "SCHED_FIFO priority 1..99 (default 0: SCHED_OTHER)")->check(CLI::Range(0, 99));
  if (const int rc = fuelpump::cli::parse(app, argc, argv); rc >= 0) return rc;
  if (case_id.empty() == scenario_file.empty()) {
    std::fprintf(stderr, "fuelpump-engine: give exactly one of --case and --scenario\n");
    return 2;
  }
  pr::Controller ctrl{};
  if (controller == "pi") ctrl = pr::Controller::kPi;
  else if (controller == "smc") ctrl = pr::Controller::kSmc;
  else ctrl = pr::Controller::kPasmc;

  rig::Scenario sc;
  try {
    sc = rig::load_scenario(case_id.empty() ? scenario_file : rig::scenario_path_for_case(case_id));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuelpump-engine: %s\n", e.what());
    return 2;
  }
  // The firmware's preview window is the default design's (2 ms); the horizon
  // sent is what it reads the demand for.
  const double horizon_s = std::round(preview_ms / 0.5) * 0.5e-3;

  fh::BusOptions opt;
  opt.rx_ids = {pr::kIdSensorFrame, pr::kIdTelemetryFlow, pr::kIdTelemetryCurrents, pr::kIdTelemetryStatus,
                pr::kIdTelemetryFaults};
  // The firmware's PwmCommands (one per PWM period, to the plant) reach this port too:
  // filtered in the kernel they never wake this process (UDP; SocketCAN always does).
  opt.filter_in_kernel = true;
  // Lockstep acts on two SensorFrames of ten (k % 10 = 0: the start and DriveControl
  // every 200; k % 10 = 1: the next tick's FuelCommand): the UDP kernel filter drops the
  // other eight before they wake this process, which runs beside the firmware on its
  // core. Where the transport cannot (SocketCAN), they come and are passed over.
  if (mode == "lockstep") {
    opt.subsample_id = pr::kIdSensorFrame;
    opt.subsample_modulus = kPwmPerSlow;
    opt.subsample_first = 2;
  }
  fh::BusOpenResult opened = fh::make_bus(bus_spec, opt);
  if (!opened) {
    std::fprintf(stderr, "fuelpump-engine: %s\n", opened.error.c_str());
    return 1;
  }
  fh::Bus& bus = *opened.bus;
  if (cpu >= 0 || priority > 0) fuelpump::rt::setup_process_thread("fuelpump-engine", cpu, priority);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGINT, on_signal);

  fuelpump::hil::EngineCommands commands;  // the two frames' alive counters
  std::uint64_t sent_fuel = 0, telemetry = 0, faults_seen = 0, wide_faults_seen = 0;
  std::uint32_t wide_faults = 0;  // every TelemetryFaults.FaultFlags bit seen
  bool unsendable = false;  // a command the codec would have clamped: stop, never send it
  auto send_fuel = [&](double t_s) {
    const double flow_m3_s = sc.flow_command_m3_s(t_s + horizon_s);
    fh::CanFrame f{};
    if (!commands.fuel(flow_m3_s, horizon_s, f)) {
      std::fprintf(stderr,
                   "fuelpump-engine: the demand at t = %.6f s (horizon %.1f ms) is %.3f L/min, outside the "
                   "FuelCommand's range %g-%g L/min: stopping rather than sending a clamped command\n",
                   t_s, horizon_s * 1e3, flow_m3_s / fuelpump::app::kM3sPerLpm, fuelpump::hil::flow_min_lpm(),
                   fuelpump::hil::flow_max_lpm());
      unsendable = true;
      g_stop = 1;
      return;
    }
    bus.send(f);
    ++sent_fuel;
  };
  auto send_control = [&](bool lockstep) {
    pr::DriveControl c{};
    c.enable = true;
    c.controller = ctrl;
    c.lockstep = lockstep;
    fh::CanFrame f{};
    if (!commands.control(c, f)) {
      std::fprintf(stderr, "fuelpump-engine: DriveControl does not encode\n");
      unsendable = true;
      g_stop = 1;
      return;
    }
    bus.send(f);
  };

  const bool lockstep = mode == "lockstep";
  const double run_s = duration_s > 0.0 ? duration_s : sc.duration_s;
  // lockstep: the last SensorFrame of the run
  const std::uint64_t frames_total = static_cast<std::uint64_t>(std::llround(run_s / kPwmPeriod_s));
  const double realtime_s = duration_s > 0.0 ? duration_s : sc.duration_s + 0.05;  // after the first SensorFrame
  fh::CanFrame frames[32];
  std::int64_t start = now_ns();  // real time: reset at the plant's first SensorFrame
  std::int64_t next_fuel = start, next_control = start;
  bool started = false;
  bool ended = false;  // lockstep: the run's last SensorFrame came (not a signal)
  // a frame that is not a SensorFrame: telemetry, counted
  const auto on_telemetry = [&](const fh::CanFrame& f) {
    if (f.id == pr::kIdTelemetryStatus) {
      pr::TelemetryStatus st{};
      if (pr::decode(f, st) == pr::RxStatus::kOk) {
        ++telemetry;
        if (st.fault_flags != 0U) ++faults_seen;
      }
    } else if (f.id == pr::kIdTelemetryFaults) {
      pr::TelemetryFaults tf{};
      if (pr::decode(f, tf) == pr::RxStatus::kOk) {
        ++telemetry;
        if (tf.fault_flags != 0U) ++wide_faults_seen;
        wide_faults |= tf.fault_flags;
      }
    } else {
      ++telemetry;
    }
  };
  while (g_stop == 0) {
    int timeout_us = 1000;
    if (!lockstep) {
      const std::int64_t now = now_ns();
      // before the plant starts, hold the schedule at t = 0
      const double t_s = started ? static_cast<double>(now - start) * 1e-9 : 0.0;
      if (started && t_s > realtime_s) break;
      if (now >= next_control) {
        send_control(false);
        next_control += 10000000;
      }
      if (now >= next_fuel) {
        send_fuel(t_s);
        next_fuel += 500000;
      }
      if (g_stop != 0) break;
      timeout_us = static_cast<int>(std::max<std::int64_t>(0, (next_fuel - now_ns()) / 1000));
    }
    const int n = bus.receive(frames, 32, timeout_us);
    for (int i = 0; i < n; ++i) {
      if (frames[i].id == pr::kIdSensorFrame) {
        if (!lockstep) {
          if (!started) {
            started = true;
            start = now_ns();
            next_fuel = start;  // the schedule's t = 0 goes out now
          }
          continue;
        }
        pr::SensorFrame s{};
        if (pr::decode(frames[i], s) != pr::RxStatus::kOk) continue;
        const std::uint32_t k = s.frame_counter;
        // the plant's own time of sample k (t = k / f_pwm), not the rounded ns stamp
        const double t_s = static_cast<double>(k) / kPwmFrequency_Hz;
        if (k == 0U) {
          if (started) std::fprintf(stderr, "fuelpump-engine: the plant started again\n");
          started = true;
          send_control(true);
          send_fuel(t_s);
        } else if (k % kFramesPerControl == 0U) {
          send_control(true);
        }
        // The FuelCommand of the slow tick at frame 10j-1 (the demand of t_{10j-1} + l_y), sent
        // on frame 10j-9, the period after the previous tick: the schedule is a function of
        // simulated time, so it can be sent ahead, and the firmware finds it there when that
        // tick's SensorFrame comes instead of holding the frame for this process (the drive
        // reads the command only at its slow tick; fuelpump-fw's lockstep board keeps a
        // command that came early until then, so every stamp and result is as before).
        // Frame 0's command is sent above; the first early one goes on frame 1.
        if (k % kPwmPerSlow == 1U) {
          const std::uint32_t tick = k + (kPwmPerSlow - 2U);  // the frame whose step runs the slow tick
          if (tick <= frames_total) send_fuel(static_cast<double>(tick) / kPwmFrequency_Hz);
        }
        // the end: the run's last SensorFrame, or the last this process is sent before it
        // (with the subsample the next one would be k + 9)
        if (k >= frames_total || (k % kPwmPerSlow == 1U && k + (kPwmPerSlow - 1U) > frames_total)) {
          g_stop = 1;
          ended = true;
        }
        if (unsendable) break;
      } else {
        on_telemetry(frames[i]);
      }
    }
  }
  // lockstep: the firmware's telemetry of the last slow tick can reach this socket after the
  // plant's last SensorFrame (two senders: the loopback keeps each sender's order, not the
  // order between them), so take what is still on its way, until 20 ms pass without a frame:
  // every telemetry frame the firmware sent is counted (tools/soak compares the count with the
  // bus log's). Before, the last one was missed now and then (hil.soak_short, 1 of 2000).
  if (ended && !unsendable) {
    for (int n = bus.receive(frames, 32, 20000); n > 0; n = bus.receive(frames, 32, 20000)) {
      for (int i = 0; i < n; ++i) {
        if (frames[i].id != pr::kIdSensorFrame) on_telemetry(frames[i]);
      }
    }
  }
  std::fprintf(stderr, "fuelpump-engine: %s, %llu FuelCommands sent, %llu telemetry frames, %llu with faults\n",
               mode.c_str(), static_cast<unsigned long long>(sent_fuel), static_cast<unsigned long long>(telemetry),
               static_cast<unsigned long long>(faults_seen));
  std::fprintf(stderr, "fuelpump-engine: %llu TelemetryFaults frames with faults, fault word seen 0x%08x\n",
               static_cast<unsigned long long>(wide_faults_seen), static_cast<unsigned>(wide_faults));
  std::fprintf(stderr, "fuelpump-engine: %s\n", fh::bus_stats_line(bus).c_str());  // dropped datagrams, per reason
  return unsendable ? kExitBadSchedule : 0;
}
