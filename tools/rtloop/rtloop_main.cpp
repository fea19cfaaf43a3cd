// fuelpump-rtloop: the firmware's fast loop alone (no bus, no plant) under the
// real-time driver, fed a synthetic steady stream at the 56 L/min point; prints
// a JSON report of its timing. See hal/rt/README.md.
#include <pthread.h>
#include <sched.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "fuelpump/cli/cli.hpp"
#include "fuelpump/core/drive.hpp"
#include "fuelpump/rt/options.hpp"
#include "fuelpump/rt/periodic.hpp"
#include "fuelpump/rt/report.hpp"
#include "fuelpump/rt/rt_thread.hpp"
#include "fuelpump/rt/system_info.hpp"
#include "fuelpump/rtloop/synthetic_stream.hpp"

namespace fc = fuelpump::core;
namespace rt = fuelpump::rt;
namespace rl = fuelpump::rtloop;

namespace {

constexpr auto kDrainPoll = std::chrono::milliseconds(5);

std::string fixed(double v, int digits) {
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(digits);
  o << v;
  return o.str();
}

// Keep the drain thread off the loop's CPU (it inherits nothing real-time:
// it is started before the loop thread's setup).
void keep_off_cpu(std::thread& t, int cpu) {
  const long n = sysconf(_SC_NPROCESSORS_ONLN);
  if (cpu < 0 || n < 2) return;
  cpu_set_t set;
  CPU_ZERO(&set);
  for (long c = 0; c < n && c < CPU_SETSIZE; ++c) {
    if (c != cpu) CPU_SET(static_cast<std::size_t>(c), &set);
  }
  pthread_setaffinity_np(t.native_handle(), sizeof(set), &set);
}

}  // namespace

int main(int argc, char** argv) {
  rt::LoopOptions opt;
  CLI::App app{"Runs Drive<float>::step alone at the loop rate on a synthetic 56 L/min sensor stream\n"
               "and prints a JSON timing report on stdout.",
               "fuelpump-rtloop"};
  std::string controller_name = "pasmc";
  std::string json_path, csv_path, events_path;
  app.add_option("--controller", controller_name, "current-loop controller (default pasmc)")
      ->check(CLI::IsMember({"pi", "smc", "pasmc"}));
  app.add_option("--json", json_path, "write the report to FILE instead of stdout");
  app.add_option("--hist-csv", csv_path, "write every histogram bin (CSV) for plotting");
  app.add_option("--events", events_path, "write the missed cycles (CSV), drained by a non-RT thread");
  rt::add_loop_options(app, opt);
  if (const int rc = fuelpump::cli::parse(app, argc, argv); rc >= 0) return rc;
  if (const std::string error = rt::loop_options_error(opt); !error.empty()) {
    std::fprintf(stderr, "fuelpump-rtloop: %s\n", error.c_str());
    return 2;
  }
  fc::ControllerKind controller = fc::ControllerKind::kPasmc;
  (void)rl::parse_controller(controller_name.c_str(), controller);  // IsMember checked the name

  // Everything the loop touches is built here, before it starts.
  rt::PeriodicConfig pc = opt.periodic();
  fc::DriveConfig<float> cfg{};
  cfg.controller = controller;
  cfg.pwm_period_s = static_cast<float>(static_cast<double>(pc.period_ns) * 1e-9);
  rl::SyntheticSensorStream stream(cfg, rl::kRatedFlow_m3_s, rl::kBusVoltage_V);
  auto drive = std::make_unique<fc::Drive<float>>();
  rl::prepare_drive(*drive, cfg, stream);
  const fc::DriveCommand<float> cmd = stream.command();
  auto events = std::make_unique<rt::EventRing>();
  auto stats = std::make_unique<rt::LoopStats>();
  pc.events = events.get();

  std::ofstream events_file;
  if (!events_path.empty()) {
    events_file.open(events_path);
    if (!events_file) {
      std::fprintf(stderr, "fuelpump-rtloop: cannot write %s\n", events_path.c_str());
      return 2;
    }
    events_file << "cycle,latency_us,exec_us,skipped_after,late_start,late_end,skipped,slow_overrun\n";
  }
  std::atomic<bool> done{false};
  std::uint64_t events_seen = 0;
  std::thread drain([&] {
    rt::LoopEvent ev{};
    for (;;) {
      const bool last = done.load(std::memory_order_acquire);
      while (events->try_pop(ev)) {
        ++events_seen;
        if (events_file) {
          events_file << ev.cycle << ',' << fixed(static_cast<double>(ev.latency_ns) * 1e-3, 3) << ','
                      << fixed(static_cast<double>(ev.exec_ns) * 1e-3, 3) << ',' << ev.skipped_after << ','
                      << ((ev.flags & rt::kEventLateStart) != 0) << ',' << ((ev.flags & rt::kEventLateEnd) != 0) << ','
                      << ((ev.flags & rt::kEventSkipped) != 0) << ',' << ((ev.flags & rt::kEventSlowOverrun) != 0)
                      << '\n';
        }
      }
      if (last) break;
      std::this_thread::sleep_for(kDrainPoll);
    }
  });
  keep_off_cpu(drain, opt.cpu);

  const rt::SystemInfo sys = rt::read_system_info();
  const rt::RtSetupResult setup = rt::setup_realtime_thread(opt.thread());

  fc::Drive<float>& d = *drive;
  fc::DriveOutput<float> out{};
  rt::run_periodic(pc, *stats, [&](rt::StepContext& c) {
    d.step(stream.at(c.executed), cmd, out);  // the next sample, skipped periods or not
    c.slow = d.telemetry().slow_tick;
  });

  done.store(true, std::memory_order_release);
  drain.join();

  const rl::OperatingPoint& op = stream.point();
  const fc::DriveTelemetry<float>& tel = d.telemetry();
  rt::ReportContext ctx;
  ctx.tool = "fuelpump-rtloop";
  ctx.system = sys;
  ctx.thread = setup;
  ctx.periodic = pc;
  ctx.events_dropped = events->dropped();
  ctx.app = {
      {"controller", rt::json_string(rl::controller_name(controller))},
      {"workload", rt::json_string("Drive<float>::step alone (no bus, no plant), synthetic steady stream")},
      {"slow_divider", std::to_string(cfg.slow_divider)},
      {"flow_command_l_min", fixed(op.flow_m3_s * 60'000.0, 3)},
      {"speed_rpm", fixed(op.omega_rad_s * 60.0 / 6.283185307179586, 1)},
      {"id_A", fixed(op.id_A, 3)},
      {"iq_A", fixed(op.iq_A, 3)},
      {"steps_per_revolution", std::to_string(op.steps_per_revolution)},
      {"events_logged", std::to_string(events_seen)},
      {"final_omega_rad_s", fixed(static_cast<double>(tel.omega_rad_s), 3)},
      {"final_u_demand_V", fixed(static_cast<double>(tel.u_demand_V), 3)},
      {"final_u_limit_V", fixed(static_cast<double>(tel.u_limit_V), 3)},
      {"final_voltage_limited", tel.voltage_limited ? "true" : "false"},
  };

  if (!csv_path.empty()) {
    std::ofstream f(csv_path);
    if (!f) {
      std::fprintf(stderr, "fuelpump-rtloop: cannot write %s\n", csv_path.c_str());
      return 2;
    }
    rt::write_histogram_csv(f, *stats);
  }
  if (json_path.empty()) {
    rt::write_json_report(std::cout, ctx, *stats);
  } else {
    std::ofstream f(json_path);
    if (!f) {
      std::fprintf(stderr, "fuelpump-rtloop: cannot write %s\n", json_path.c_str());
      return 2;
    }
    rt::write_json_report(f, ctx, *stats);
  }
  return 0;
}
