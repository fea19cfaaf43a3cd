// fuelpump-pwm-echo: a firmware STAND-IN for timing the rig's own loop (issue 14),
// not firmware: no control law. It answers every SensorFrame at once with a
// PwmCommand for that frame (all duties 0.5, enable off: the plant's inverter is
// off, its RK4 of the whole plant runs as always), so a real-time run of
// fuelpump-plant against it measures what the emulator and the bus alone keep at a
// PWM rate the firmware has no design for (tools/bench-rig's "stand-in" part, 10 kHz
// beside 20 kHz). It ends on SIGTERM/SIGINT and prints what it answered.
//
//   fuelpump-pwm-echo --bus BUS [--cpu N] [--priority P]
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <string>

#include "fuelpump/cli/cli.hpp"
#include "fuelpump/hal/bus_factory.hpp"
#include "fuelpump/protocol/codec.hpp"
#include "fuelpump/rt/rt_thread.hpp"

namespace {
volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }
}  // namespace

int main(int argc, char** argv) {
  namespace fh = fuelpump::hal;
  namespace pr = fuelpump::protocol;
  std::string bus_spec;
  int cpu = -1, priority = 0;
  CLI::App app{"A firmware stand-in without a control law: answers every SensorFrame with PWM off",
               "fuelpump-pwm-echo"};
  app.add_option("--bus", bus_spec, std::string("the bus to the plant: ") + fh::kBusSpecSyntax)->required();
  app.add_option("--cpu", cpu, "pin to CPU N (default -1: not pinned)")->check(CLI::Range(-1, 4095));
  app.add_option("--priority", priority, "SCHED_FIFO priority 1..99 (default 0: SCHED_OTHER)")->check(CLI::Range(0, 99));
  if (const int rc = fuelpump::cli::parse(app, argc, argv); rc >= 0) return rc;
  fh::BusOptions opt;
  opt.rx_ids = {pr::kIdSensorFrame};
  fh::BusOpenResult opened = fh::make_bus(bus_spec, opt);
  if (!opened) {
    std::fprintf(stderr, "fuelpump-pwm-echo: %s\n", opened.error.c_str());
    return 1;
  }
  fh::Bus& bus = *opened.bus;
  if (cpu >= 0 || priority > 0) fuelpump::rt::setup_process_thread("fuelpump-pwm-echo", cpu, priority);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGINT, on_signal);
  std::uint64_t answered = 0, bad = 0, send_failed = 0;
  std::uint32_t counter = 0;
  fh::CanFrame frames[32];
  while (g_stop == 0) {
    const int n = bus.receive(frames, 32, 1000);
    if (n < 0) {
      std::fprintf(stderr, "fuelpump-pwm-echo: receive failed: %s\n", bus.last_error());
      return 1;
    }
    for (int i = 0; i < n; ++i) {
      pr::SensorFrame s{};
      if (pr::decode(frames[i], s) != pr::RxStatus::kOk) {
        ++bad;
        continue;
      }
      pr::PwmCommand p{};
      for (float& d : p.duty) d = 0.5F;
      p.enable = false;
      p.sensor_counter = s.frame_counter;
      p.frame_counter = counter++;
      fh::CanFrame f{};
      pr::encode(p, f);
      if (bus.send(f)) {
        ++answered;
      } else {
        ++send_failed;
      }
    }
  }
  std::fprintf(stderr, "fuelpump-pwm-echo: %llu SensorFrames answered, %llu bad frames, %llu sends failed\n",
               static_cast<unsigned long long>(answered), static_cast<unsigned long long>(bad),
               static_cast<unsigned long long>(send_failed));
  return send_failed == 0 && bad == 0 ? 0 : 1;
}
