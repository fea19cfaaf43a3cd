// fuelpump-fw: the firmware on the Linux HAL. It reacts to frames: every
// SensorFrame runs one current-loop step (the slow loop every 10th) and is
// answered by a PwmCommand; FuelCommand/DriveControl come from the engine
// controller; telemetry goes back every 10 ms. Lockstep or real time is the
// engine controller's choice (DriveControl.lockstep); see hil_io_link.hpp.
//
//   fuelpump-fw --bus BUS [--bus-log FILE] [--step-log FILE] [--max-steps N] [--quiet]
//
// --step-log writes, at exit, one CSV row per drive step (firmware_step_log.hpp
// columns) for tools/hil's report, and --bus-log every frame (candump -l); both
// are kept in preallocated memory while running (--max-steps steps, three frames
// a step) so the loop does no file I/O.
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <memory>
#include <string>
#include <vector>

#include "fuelpump/app/hil_io_link.hpp"
#include "fuelpump/hal/bus_factory.hpp"
#include "fuelpump/hal/candump_log.hpp"
#include "fuelpump/rt/clock.hpp"
#include "fuelpump/rt/options.hpp"
#include "fuelpump/rt/rt_thread.hpp"
#include "firmware_step_log.hpp"
#include "fuelpump_preview_gains_default.hpp"

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

std::uint64_t monotonic_us() { return static_cast<std::uint64_t>(fuelpump::rt::monotonic_ns() / 1000); }

class BusOutbox final : public fuelpump::app::Outbox {
 public:
  explicit BusOutbox(fuelpump::hal::Bus& bus) : bus_(bus) {}
  void send(const fuelpump::hal::CanFrame& f) override {
    if (!bus_.send(f)) ++failed;
  }
  std::uint64_t failed = 0;

 private:
  fuelpump::hal::Bus& bus_;
};

// Every frame sent and received, kept in memory (preallocated) and written as
// candump -l at exit: no file I/O on the fast path. Frames beyond the capacity
// are counted, never silently lost.
class RecordingBus final : public fuelpump::hal::Bus {
 public:
  RecordingBus(fuelpump::hal::Bus& inner, std::size_t capacity) : inner_(inner) { rec_.reserve(capacity); }
  using Bus::receive;
  bool send(const fuelpump::hal::CanFrame& f) override {
    keep(f, fuelpump::hal::realtime_ns());
    return inner_.send(f);
  }
  int receive(fuelpump::hal::CanFrame* out, int max, int timeout_us, std::int64_t* stamps_ns) override {
    std::int64_t local[64];
    std::int64_t* stamps = stamps_ns != nullptr ? stamps_ns : local;
    const int n = inner_.receive(out, stamps_ns != nullptr ? max : (max > 64 ? 64 : max), timeout_us, stamps);
    for (int i = 0; i < n; ++i) keep(out[i], stamps[i]);
    return n;
  }
  const char* name() const override { return inner_.name(); }
  const char* last_error() const override { return inner_.last_error(); }
  fuelpump::hal::BusStats stats() const override { return inner_.stats(); }
  bool write(fuelpump::hal::CandumpWriter& w) const {
    bool ok = true;
    for (const Rec& r : rec_) ok = w.write(r.frame, r.stamp_ns) && ok;
    return w.flush() && ok;
  }
  std::uint64_t dropped() const { return dropped_; }

 private:
  struct Rec {
    fuelpump::hal::CanFrame frame;
    std::int64_t stamp_ns;
  };
  void keep(const fuelpump::hal::CanFrame& f, std::int64_t stamp_ns) {
    if (rec_.size() < rec_.capacity()) {
      rec_.push_back({f, stamp_ns});
    } else {
      ++dropped_;
    }
  }
  fuelpump::hal::Bus& inner_;
  std::vector<Rec> rec_;
  std::uint64_t dropped_ = 0;
};

int usage(const char* why) {
  std::fprintf(stderr,
               "fuelpump-fw: %s\nusage: fuelpump-fw --bus BUS [--bus-log FILE] [--step-log FILE] [--max-steps N] "
               "[--quiet] [--cpu N] [--priority P]\n  BUS: %s\n",
               why, fuelpump::hal::kBusSpecSyntax);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  namespace fa = fuelpump::app;
  namespace fh = fuelpump::hal;
  std::string bus_spec;
  std::string bus_log;
  std::string step_log;
  std::size_t max_steps = 2000000;
  bool quiet = false;
  int cpu = -1, priority = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string { return i + 1 < argc ? argv[++i] : std::string(); };
    if (a == "--bus") {
      bus_spec = value();
    } else if (a == "--bus-log") {
      bus_log = value();
    } else if (a == "--step-log") {
      step_log = value();
    } else if (a == "--max-steps") {
      char* end = nullptr;
      const std::string v = value();
      max_steps = std::strtoull(v.c_str(), &end, 10);
      if (v.empty() || *end != '\0' || max_steps == 0) return usage("--max-steps takes a positive integer");
    } else if (a == "--cpu" || a == "--priority") {
      long long n = 0;
      const std::string v = value();
      if (!fuelpump::rt::parse_int(v, n) || n < (a == "--cpu" ? -1 : 0) || n > 99) {
        return usage((a + ": '" + v + "' is not a valid value").c_str());
      }
      (a == "--cpu" ? cpu : priority) = static_cast<int>(n);
    } else if (a == "--quiet") {
      quiet = true;
    } else {
      return usage(("unknown argument '" + a + "'").c_str());
    }
  }
  if (bus_spec.empty()) return usage("--bus is required");

  fh::BusOptions opt;
  opt.rx_ids.assign(std::begin(fuelpump::protocol::kFirmwareRxIds), std::end(fuelpump::protocol::kFirmwareRxIds));
  fh::BusOpenResult opened = fh::make_bus(bus_spec, opt);
  if (!opened) {
    std::fprintf(stderr, "fuelpump-fw: %s\n", opened.error.c_str());
    return 1;
  }
  std::unique_ptr<fh::CandumpWriter> log;
  std::unique_ptr<RecordingBus> recording;
  fh::Bus* bus = opened.bus.get();
  if (!bus_log.empty()) {
    std::string err;
    const std::string iface = bus_spec.rfind("socketcan:", 0) == 0 ? bus_spec.substr(10) : "udp0";
    log = fh::CandumpWriter::open(bus_log, iface, &err);
    if (!log) {
      std::fprintf(stderr, "fuelpump-fw: %s\n", err.c_str());
      return 1;
    }
    recording = std::make_unique<RecordingBus>(*bus, 3 * max_steps + 1024);  // sensor + pwm + commands
    bus = recording.get();
  }

  fa::AppConfig cfg;
  cfg.drive.preview = fuelpump::core::generated::kPreviewGainsDefault;
  fa::HilIoLink app;  // the one application, behind this board's HIL I/O link
  app.configure(cfg);
  BusOutbox outbox(*bus);
  std::vector<fuelpump::fw::StepRecord> steps;
  steps.reserve(max_steps);
  std::uint64_t steps_not_logged = 0;
  std::signal(SIGTERM, on_signal);
  std::signal(SIGINT, on_signal);
  if (cpu >= 0 || priority > 0) fuelpump::rt::setup_process_thread("fuelpump-fw", cpu, priority);
  if (!quiet) std::fprintf(stderr, "fuelpump-fw: on %s, waiting for the engine controller\n", bus->name());

  auto log_step = [&]() {
    if (steps.size() < max_steps) {
      steps.push_back(fuelpump::fw::step_record(app));
    } else {
      ++steps_not_logged;
    }
  };
  fh::CanFrame frames[32];
  while (g_stop == 0) {
    const int n = bus->receive(frames, 32, 1000);
    if (n < 0) {
      std::fprintf(stderr, "fuelpump-fw: receive failed: %s\n", bus->last_error());
      return 1;
    }
    for (int i = 0; i < n; ++i) {
      if (app.on_frame(frames[i], monotonic_us(), outbox)) log_step();
    }
    if (app.poll(monotonic_us(), outbox)) log_step();  // a held lockstep frame released (engine controller silent)
  }

  const fa::AppCounters& c = app.app().counters();
  const fa::HilLinkCounters& io = app.counters();
  if (!quiet) {
    const fuelpump::protocol::RejectCounters rej = app.app().commands().rejects();
    std::fprintf(stderr, "fuelpump-fw: commands accepted: fuel %u, control %u; rejected %u:",
                 app.app().commands().fuel().channel().accepted(), app.app().commands().control().channel().accepted(),
                 rej.total());
    for (unsigned r = 0; r < fuelpump::protocol::kRejectReasonCount; ++r) {
      const auto why = static_cast<fuelpump::protocol::RxStatus>(r + 1U);
      if (rej.of(why) != 0U) std::fprintf(stderr, " %s %u", fuelpump::protocol::to_string(why), rej.of(why));
    }
    std::fprintf(stderr, "\n");
    std::fprintf(stderr,
                 "fuelpump-fw: %llu steps, %llu sensor frames (%llu lost, %llu repeated, %llu bad), %llu safe stops, "
                 "%llu recoveries, %u command frames rejected, %llu send failures\n",
                 static_cast<unsigned long long>(c.steps), static_cast<unsigned long long>(io.sensor_frames),
                 static_cast<unsigned long long>(io.sensor_lost), static_cast<unsigned long long>(io.sensor_repeated),
                 static_cast<unsigned long long>(io.sensor_rejected), static_cast<unsigned long long>(c.safe_stops),
                 static_cast<unsigned long long>(c.recoveries), app.app().commands().rejects().total(),
                 static_cast<unsigned long long>(outbox.failed));
  }
  if (steps_not_logged != 0U) {
    std::fprintf(stderr, "fuelpump-fw: step log full: %llu steps not logged (raise --max-steps)\n",
                 static_cast<unsigned long long>(steps_not_logged));
  }
  if (recording) {
    if (!recording->write(*log)) std::fprintf(stderr, "fuelpump-fw: cannot write %s\n", bus_log.c_str());
    if (recording->dropped() != 0U) {
      std::fprintf(stderr, "fuelpump-fw: bus log full: %llu frames not logged (raise --max-steps)\n",
                   static_cast<unsigned long long>(recording->dropped()));
    }
  }
  if (!step_log.empty() && !fuelpump::fw::write_step_log(step_log, steps)) {
    std::fprintf(stderr, "fuelpump-fw: cannot write %s\n", step_log.c_str());
    return 1;
  }
  return 0;
}
