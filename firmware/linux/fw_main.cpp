// fuelpump-fw: the firmware on the Linux HAL. It reacts to frames: every
// SensorFrame runs one current-loop step (the slow loop every 10th) and is
// answered by a PwmCommand; FuelCommand/DriveControl come from the engine
// controller; telemetry goes back every 10 ms. Lockstep or real time is the
// engine controller's choice (DriveControl.lockstep); see hil_io_link.hpp.
//
//   fuelpump-fw --bus BUS [--bus-log FILE] [--step-log FILE] [--max-steps N] [--quiet]
//               [--arith float|fixed] [--sat-log FILE] [--watchdog-ms MS]
//
// The watchdog (fuelpump/rt/loop_watchdog.hpp): the main loop kicks it on every
// turn (at least every millisecond: the bus receive waits at most 1 ms). If the
// loop does not come round for --watchdog-ms (default 1000, 0 = none; sized for
// the host's scheduling stalls, not the drive), the watchdog's thread answers the
// SensorFrame in hand with the PWM off (PwmCommand enable 0: the plant applies
// it), says so, and ends the process with status 5, as an MCU's watchdog resets
// it (the logs' last buffers are not flushed then: the loop that owns them is
// stalled).
// --test-hang-at-frame N (tests only): the loop hangs on receiving SensorFrame N.
//
// --step-log writes one CSV row per PwmCommand sent (firmware_step_log.hpp
// columns: a drive step, or the PWM off with which a stopped drive still answers)
// for tools/hil's report, and --bus-log every frame (candump -l, in time order);
// both stream as the run goes through fixed buffers (about 1 MiB and 5 MB), so
// memory does not grow with the run; the loop's file I/O is one write(2) of a
// full buffer now and then. The step log holds at most --max-steps rows; steps
// beyond are counted and said.
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <string>
#include <vector>

#include "fuelpump/app/fixed_counters_record.hpp"
#include "fuelpump/app/hil_io_link.hpp"
#include "fuelpump/cli/cli.hpp"
#include "fuelpump/hal/bus_factory.hpp"
#include "fuelpump/hal/candump_log.hpp"
#include "fuelpump/rt/clock.hpp"
#include "fuelpump/rt/loop_watchdog.hpp"
#include "fuelpump/rt/options.hpp"
#include "fuelpump/rt/rt_thread.hpp"
#include "firmware_step_log.hpp"
#include "recording_bus.hpp"
#include "fuelpump_preview_gains_default.hpp"

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

std::uint64_t monotonic_us() { return static_cast<std::uint64_t>(fuelpump::rt::monotonic_ns() / 1000); }

class BusOutbox final : public fuelpump::app::Outbox {
 public:
  explicit BusOutbox(fuelpump::hal::Bus& bus) : bus_(bus) {}
  void send(const fuelpump::hal::CanFrame& f) override {
    {
      const std::lock_guard<std::timed_mutex> lock(send_mutex);  // the watchdog sends too
      if (!bus_.send(f)) ++failed;
    }
    // Every PwmCommand is what the plant applies for one period, stepped or not
    // (a stopped drive answers with its PWM off): the step log keeps each one.
    fuelpump::protocol::PwmCommand p{};
    if (f.id == fuelpump::protocol::kIdPwmCommand && on_pwm &&
        fuelpump::protocol::decode(f, p) == fuelpump::protocol::RxStatus::kOk) {
      on_pwm(p);
    }
  }
  std::uint64_t failed = 0;
  std::function<void(const fuelpump::protocol::PwmCommand&)> on_pwm;
  std::timed_mutex send_mutex;

 private:
  fuelpump::hal::Bus& bus_;
};

// Every frame sent and received, streamed to the bus log in time order (recording_bus.hpp).
using fuelpump::fw::RecordingBus;

// The FuelCommands that came ahead of the slow tick that needs them (lockstep, see
// the main loop): a fixed ring, oldest first. The engine controller is at most one
// slow period ahead, so one waits at a time; a full ring refuses (push false) and
// the frame goes to the application at once.
class EarlyCommands {
 public:
  bool push(const fuelpump::hal::CanFrame& f) {
    if (size_ == kCapacity) return false;
    ring_[(head_ + size_) % kCapacity] = f;
    ++size_;
    return true;
  }
  bool pop(fuelpump::hal::CanFrame& f) {
    if (size_ == 0) return false;
    f = ring_[head_];
    head_ = (head_ + 1) % kCapacity;
    --size_;
    return true;
  }

 private:
  static constexpr std::size_t kCapacity = 8;
  fuelpump::hal::CanFrame ring_[kCapacity]{};
  std::size_t head_ = 0;
  std::size_t size_ = 0;
};

// 600 s at 20 kHz (the scenario format's longest run) and the 1000 spare steps tools/hil adds.
constexpr std::size_t kMaxSteps = 12'001'000;
constexpr int kExitWatchdog = 5;  // the control loop stalled: PWM off sent, process ended

}  // namespace

int main(int argc, char** argv) {
  namespace fa = fuelpump::app;
  namespace fh = fuelpump::hal;
  std::string bus_spec;
  std::string bus_log;
  std::string step_log;
  std::string arith = "float";
  std::string sat_log;
  std::size_t max_steps = 2000000;
  bool quiet = false;
  int cpu = -1, priority = 0;
  std::int64_t watchdog_ms = 1000;
  std::int64_t hang_at_frame = -1;
  double overspeed_rpm = 0.0;
  CLI::App cli{std::string("The firmware on the Linux HAL: reacts to frames on BUS.\n  BUS: ") +
                   fuelpump::hal::kBusSpecSyntax,
               "fuelpump-fw"};
  cli.add_option("--bus", bus_spec, "the bus to the plant and the engine controller")->required();
  cli.add_option("--bus-log", bus_log, "write every frame (candump -l, streamed)");
  cli.add_option("--step-log", step_log, "write one CSV row per PwmCommand sent (drive step or PWM off; streamed)");
  // 12e6 is 10 min at 20 kHz: about 2.4 GB of step log and 1.5 GB of bus log on disk.
  cli.add_option("--max-steps", max_steps, "steps the step log holds at most (default 2000000)")
      ->check(CLI::Range(std::size_t{1}, kMaxSteps));
  cli.add_option("--cpu", cpu, "pin to CPU N (default -1: not pinned)")->check(CLI::Range(-1, 4095));
  cli.add_option("--priority", priority, "SCHED_FIFO priority 1..99 (default 0: SCHED_OTHER)")
      ->check(CLI::Range(0, 99));
  cli.add_flag("--quiet", quiet, "no start and exit summary on stderr");
  cli.add_option("--arith", arith, "the control core's arithmetic: float (float32, default) or fixed (integer step)")
      ->check(CLI::IsMember({"float", "fixed"}));
  cli.add_option("--sat-log", sat_log, "with --arith fixed: write the per-stage arithmetic events at exit (CSV)");
  cli.add_option("--watchdog-ms", watchdog_ms, "stalled control loop: PWM off and exit 5 after MS (default 1000, 0 off)")
      ->check(CLI::Range(std::int64_t{0}, std::int64_t{60000}));
  cli.add_option("--overspeed-rpm", overspeed_rpm,
                 "tests only: the overspeed trip in rpm instead of 9000 (the plant cannot reach 9000 rpm)")
      ->check(CLI::Range(100.0, 20000.0))
      ->group("Tests only");
  cli.add_option("--test-hang-at-frame", hang_at_frame, "tests only: the control loop hangs on SensorFrame N")
      ->check(CLI::Range(std::int64_t{0}, std::int64_t{0xFFFFFFFF}))
      ->group("Tests only");
  if (const int rc = fuelpump::cli::parse(cli, argc, argv); rc >= 0) return rc;
  if (!sat_log.empty() && arith != "fixed") {
    std::fprintf(stderr, "fuelpump-fw: --sat-log needs --arith fixed (the float core counts no arithmetic events)\n");
    return 2;
  }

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
    recording = std::make_unique<RecordingBus>(*bus, *log);
    bus = recording.get();
  }
  std::unique_ptr<fuelpump::fw::StepLogWriter> steps;
  if (!step_log.empty()) {
    std::string err;
    steps = fuelpump::fw::open_step_log(step_log, &err);
    if (!steps) {
      std::fprintf(stderr, "fuelpump-fw: %s\n", err.c_str());
      return 1;
    }
  }

  fa::AppConfig cfg;
  cfg.drive.preview = fuelpump::core::generated::kPreviewGainsDefault;
  cfg.arith = arith == "fixed" ? fa::Arith::kFixed : fa::Arith::kFloat;
  if (overspeed_rpm > 0.0) cfg.limits.overspeed_rad_s = fa::rad_s_from_rpm(overspeed_rpm);
  fa::HilIoLink app;  // the one application, behind this board's HIL I/O link
  app.configure(cfg);
  BusOutbox outbox(*bus);
  std::uint64_t steps_not_logged = 0;
  std::signal(SIGTERM, on_signal);
  std::signal(SIGINT, on_signal);
  if (cpu >= 0 || priority > 0) fuelpump::rt::setup_process_thread("fuelpump-fw", cpu, priority);
  if (!quiet) std::fprintf(stderr, "fuelpump-fw: on %s, waiting for the engine controller\n", bus->name());

  // One row per PwmCommand sent, as fuelpump-sim keeps one per period: the
  // drive's record with the duties the plant got (those of the step, or the PWM
  // off of a stopped drive, 0.5 with enable false) and the SensorFrame they answer.
  outbox.on_pwm = [&](const fuelpump::protocol::PwmCommand& p) {
    if (!steps) return;
    if (steps->rows() < max_steps) {
      fuelpump::fw::StepRecord r = fuelpump::fw::step_record(app.app(), p.sensor_counter);
      for (int i = 0; i < 6; ++i) r.duty[i] = p.duty[i];
      steps->write(r);
    } else {
      ++steps_not_logged;
    }
  };
  // The SensorFrame in hand (received, maybe not answered yet): the watchdog's PWM off answers it.
  std::atomic<std::int64_t> sensor_in_hand{-1};
  fh::Bus& raw_bus = *opened.bus;  // the watchdog bypasses the recording (its buffers are the loop's)
  auto on_stall = [&](std::int64_t stalled_ns) {
    const std::int64_t k = sensor_in_hand.load();
    bool sent = false, locked = outbox.send_mutex.try_lock_for(std::chrono::milliseconds(10));
    if (k >= 0) {
      fuelpump::protocol::PwmCommand off{};
      for (float& d : off.duty) d = 0.5F;
      off.enable = false;
      off.sensor_counter = static_cast<std::uint32_t>(k);
      off.frame_counter = 0xFFFFFFFFu;  // the watchdog's own, not the link's sequence
      fh::CanFrame f{};
      fuelpump::protocol::encode(off, f);
      sent = raw_bus.send(f);
    }
    std::fprintf(stderr,
                 "fuelpump-fw: watchdog: the control loop stalled for %.1f ms (limit %lld ms) at SensorFrame %lld: "
                 "%s%s; ending with status %d\n",
                 static_cast<double>(stalled_ns) * 1e-6, static_cast<long long>(watchdog_ms), static_cast<long long>(k),
                 k < 0 ? "no SensorFrame yet, nothing to answer" : sent ? "PWM off sent" : "PWM off NOT sent (bus error)",
                 locked ? "" : " (the loop held the bus)", kExitWatchdog);
    std::fflush(stderr);
    std::_Exit(kExitWatchdog);
  };
  std::unique_ptr<fuelpump::rt::LoopWatchdog> watchdog;
  if (watchdog_ms > 0) watchdog = std::make_unique<fuelpump::rt::LoopWatchdog>(watchdog_ms, priority, on_stall);
  // Lockstep: the engine controller sends each slow tick's FuelCommand ahead, in the
  // period after the previous tick (fuelpump-engine), so it is not on the round trip
  // of the tick's period. A FuelCommand that comes while the drive runs in lockstep
  // and no SensorFrame is held for it waits here, in arrival order, and goes to the
  // application right after the next SensorFrame that the link holds for its command:
  // the moment, and so the simulated-time stamp, at which it came before it was sent
  // ahead. Every result and every E2E timeout is as it was. Anything else (real time,
  // a stopped drive, a held frame) goes at once, and whatever waits when that changes.
  EarlyCommands early;
  std::uint64_t early_released = 0;  // held SensorFrames whose FuelCommand had come ahead
  bool holding = false;  // the last SensorFrame is held for its command (not stepped yet)
  auto deliver = [&](const fh::CanFrame& f) {
    if (app.on_frame(f, monotonic_us(), outbox)) holding = false;  // answers are logged by outbox.on_pwm
  };
  auto may_wait = [&] { return app.lockstep() && app.app().state() == fuelpump::protocol::DriveState::kRunning; };
  auto flush_early = [&] {
    fh::CanFrame f{};
    while (early.pop(f)) deliver(f);
  };
  fh::CanFrame frames[32];
  while (g_stop == 0) {
    if (watchdog) watchdog->kick();
    const int n = bus->receive(frames, 32, 1000);
    if (n < 0) {
      std::fprintf(stderr, "fuelpump-fw: receive failed: %s\n", bus->last_error());
      return 1;
    }
    for (int i = 0; i < n; ++i) {
      if (frames[i].id == fuelpump::protocol::kIdSensorFrame) {
        fuelpump::protocol::SensorFrame s{};
        if (fuelpump::protocol::decode(frames[i], s) == fuelpump::protocol::RxStatus::kOk) {
          sensor_in_hand.store(s.frame_counter);
          if (static_cast<std::int64_t>(s.frame_counter) == hang_at_frame) {
            for (;;) std::this_thread::sleep_for(std::chrono::milliseconds(1));  // tests only: the loop hangs
          }
        }
        const std::uint64_t held_before = app.counters().held_for_command;
        deliver(frames[i]);
        holding = app.counters().held_for_command != held_before;
        fh::CanFrame f{};
        while (holding && early.pop(f)) {  // the command this frame waits for, if it came early
          ++early_released;
          deliver(f);
        }
      } else if (frames[i].id == fuelpump::protocol::kIdFuelCommand && !holding && may_wait() && early.push(frames[i])) {
        // kept for the SensorFrame of its tick (a full queue delivers at once, above never)
      } else {
        deliver(frames[i]);
      }
      if (!may_wait()) flush_early();
    }
    if (app.poll(monotonic_us(), outbox)) holding = false;  // a held lockstep frame released, or a timeout's PWM off
    if (!may_wait()) flush_early();
  }
  flush_early();  // none is left unseen: the E2E counters below count every FuelCommand received
  watchdog.reset();  // the loop is over: writing the logs may take longer than the limit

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
  if (!quiet) {
    std::fprintf(stderr, "fuelpump-fw: lockstep: %llu sensor frames held for their command, %llu waits abandoned\n",
                 static_cast<unsigned long long>(io.held_for_command),
                 static_cast<unsigned long long>(io.command_wait_abandoned));
    std::fprintf(stderr, "fuelpump-fw: lockstep: %llu of the held frames found their FuelCommand come ahead\n",
                 static_cast<unsigned long long>(early_released));
  }
  // What else arrived on the bus (e.g. random datagrams on a UDP port), even when
  // quiet if anything was dropped.
  if (!quiet || bus->stats().rx_dropped != 0U) {
    std::fprintf(stderr, "fuelpump-fw: %s\n", fh::bus_stats_line(*bus).c_str());
  }
  if (steps_not_logged != 0U) {
    std::fprintf(stderr, "fuelpump-fw: step log full: %llu steps not logged (raise --max-steps)\n",
                 static_cast<unsigned long long>(steps_not_logged));
  }
  int exit_status = 0;
  if (recording) {
    if (!recording->finish()) {
      std::fprintf(stderr, "fuelpump-fw: cannot write %s\n", bus_log.c_str());
      exit_status = 1;
    }
    if (!quiet || recording->forced_writes() != 0U || recording->out_of_order() != 0U) {
      std::fprintf(stderr,
                   "fuelpump-fw: bus log: %llu frames, %llu forced writes (buffer full before the time order "
                   "settled), %llu frames logged after a later one\n",
                   static_cast<unsigned long long>(recording->logged()),
                   static_cast<unsigned long long>(recording->forced_writes()),
                   static_cast<unsigned long long>(recording->out_of_order()));
    }
  }
  if (cfg.arith == fa::Arith::kFixed) {
    const fuelpump::fw::FixedCountersRecord rec{app.app().drive().fixed_drive().fixed().counters(),
                                               app.app().drive().fixed_drive().boundary_counter()};
    const std::uint64_t total = rec.drive.total() + rec.boundary.total();
    if (!quiet || total != 0U) {
      std::fprintf(stderr, "fuelpump-fw: fixed-point arithmetic events (saturated, /0, NaN, domain): %llu\n",
                   static_cast<unsigned long long>(total));
    }
    if (!sat_log.empty()) {
      std::uint32_t v[fuelpump::fw::kFixedCounterColumns];
      fuelpump::fw::fixed_counter_values(rec, v);
      std::FILE* f = std::fopen(sat_log.c_str(), "w");
      bool ok = f != nullptr && std::fprintf(f, "%s\n", fuelpump::fw::kFixedCountersHeader) > 0;
      for (std::size_t i = 0; ok && i < fuelpump::fw::kFixedCounterColumns; ++i) {
        ok = std::fprintf(f, i + 1 < fuelpump::fw::kFixedCounterColumns ? "%u," : "%u\n", v[i]) > 0;
      }
      if (f != nullptr && std::fclose(f) != 0) ok = false;
      if (!ok) {
        std::fprintf(stderr, "fuelpump-fw: cannot write %s\n", sat_log.c_str());
        return 1;
      }
    }
  }
  if (steps && !steps->close()) {
    std::fprintf(stderr, "fuelpump-fw: cannot write %s\n", step_log.c_str());
    return 1;
  }
  return exit_status;
}
