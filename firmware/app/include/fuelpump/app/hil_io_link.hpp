#pragma once
// The HIL I/O link of a board whose sensors and PWM unit are the plant
// emulator's frames: SensorFrame 0x101 in, PwmCommand 0x100 out (the Linux
// process fuelpump-fw, and the Cortex-M image in the rig under QEMU). It turns
// each SensorFrame into the application's fast step and its duties into the
// PwmCommand that answers it, and keeps what only such a link has:
//   - the frame counters: a lost or repeated SensorFrame is counted, a repeat is
//     never applied twice, a plant that starts again (counter back to 0)
//     restarts the application from standby;
//   - the I/O watchdog: only a valid, new SensorFrame refreshes it; silence for
//     io_timeout_us (wall clock; lockstep_io_timeout_us in lockstep) is a lost
//     sample stream;
//   - lockstep (DriveControl.lockstep): the plant owns time. A SensorFrame is
//     held, not answered, until the FuelCommand that the engine controller
//     sends for it has been accepted (one at the start, then one per slow-loop
//     period; fuelpump-engine sends each ahead, on the period after the previous
//     tick, and one that comes early counts until its tick: command_ready()
//     compares the commands accepted since the start with the slow ticks run);
//     only a tick whose command has not come holds its frame; then the drive
//     steps once and answers. If no command comes for lockstep_grace_us of wall
//     clock, the engine controller is taken as gone: the link stops waiting,
//     and the E2E timeouts (50 ms of simulated time) make the safe stop, with
//     the command timeout as its reason;
//   - the one clock the application runs on: it advances with the wall clock in
//     real time and with the SensorFrames' simulated time in lockstep, never
//     backwards (a plant that starts again does not rewind it), so a switch of
//     mode, a safe stop or a new run never leaves a stamp in another time base.
// No OS, no heap.
#include <cstdint>

#include "fuelpump/app/firmware_app.hpp"

namespace fuelpump::app {

struct HilLinkConfig {
  std::uint64_t io_timeout_us = 20000;  // SensorFrame silence before a safe stop (wall clock, real time)
  // Lockstep: the plant waits for us, so silence means the plant is gone; wall clock.
  std::uint64_t lockstep_io_timeout_us = 5000000;
  // Wall clock a held lockstep frame waits for the engine controller: long enough that
  // a busy host's scheduling stall (seconds are rare, hundreds of ms are not, and the
  // emulated MCU's clock follows the host's) does not break a run's determinism,
  // shorter than the lockstep I/O timeout, so a silent engine controller is a command
  // timeout, not a lost plant.
  std::uint64_t lockstep_grace_us = 1000000;
};

struct HilLinkCounters {
  std::uint64_t sensor_frames = 0;
  std::uint64_t sensor_lost = 0;             // counter jumps (frames missing)
  std::uint64_t sensor_repeated = 0;         // counter did not advance
  std::uint64_t sensor_rejected = 0;         // a frame on the I/O link that does not decode
  std::uint64_t held_for_command = 0;        // lockstep: SensorFrames that waited for their FuelCommand
  std::uint64_t command_wait_abandoned = 0;  // lockstep: waits given up (engine controller silent)
};

class HilIoLink {
 public:
  void configure(const AppConfig& app, const HilLinkConfig& link = {}) {
    app_.configure(app);
    cfg_ = link;
  }

  const FirmwareApp& app() const { return app_; }
  const HilLinkCounters& counters() const { return n_; }
  bool lockstep() const { return app_.control().lockstep; }
  std::uint64_t clock_us() const { return clock_us_; }
  std::uint32_t last_sensor_counter() const { return sensor_.frame_counter; }

  // Every received frame. now_us: the local monotonic clock (wall clock).
  // Returns true when a drive step ran (app().last_output() is new).
  bool on_frame(const CanFrame& f, std::uint64_t now_us, Outbox& out) {
    advance_wall(now_us);
    if (f.id == pr::kIdSensorFrame) return on_sensor(f, now_us, out);
    const std::uint64_t before = app_.fuel_commands_since_start();
    app_.on_command(f, clock_us_);
    if (app_.fuel_commands_since_start() != before) wait_abandoned_ = false;  // the engine controller is back
    // A SensorFrame held for its command may go now.
    if (holding_) {
      if (app_.state() != pr::DriveState::kRunning && app_.ready_to_start()) {
        holding_ = false;
        // lockstep: the plant waits for this very frame; real time: it is old, start on the next
        if (lockstep()) return step(pending_, out);
      } else if (app_.state() == pr::DriveState::kRunning && command_ready()) {
        holding_ = false;
        return step(pending_, out);
      }
    }
    return false;
  }

  // Timeouts that no frame triggers (call every millisecond or so). Returns
  // true when a drive step ran (a held lockstep frame released).
  bool poll(std::uint64_t now_us, Outbox& out) {
    advance_wall(now_us);
    if (app_.state() != pr::DriveState::kRunning) return false;
    // The mode before a stop: a safe stop forgets DriveControl, and with it lockstep.
    const bool was_lockstep = lockstep();
    const std::uint64_t io_timeout_us = was_lockstep ? cfg_.lockstep_io_timeout_us : cfg_.io_timeout_us;
    if (now_us - last_io_us_ > io_timeout_us) {  // lockstep: the plant is gone
      if (app_.sample_stream_lost(out) && !was_lockstep) send_pwm_off(out);
      return false;
    }
    if (holding_ && lockstep() && now_us - hold_since_us_ > cfg_.lockstep_grace_us) {
      // The engine controller is silent: stop waiting; its commands now age in
      // simulated time and time out like any other.
      wait_abandoned_ = true;
      ++n_.command_wait_abandoned;
      holding_ = false;
      return step(pending_, out);
    }
    if (app_.poll(clock_us_, out)) {
      // lockstep, a frame held for its command: it is answered now (the stopped
      // drive's PWM off) and never stepped again later, on a restart, as a stale sample
      if (was_lockstep && holding_) {
        holding_ = false;
        return step(pending_, out);
      }
      if (!was_lockstep) send_pwm_off(out);  // real time: the plant is told at once
    }
    return false;
  }

 private:
  bool on_sensor(const CanFrame& f, std::uint64_t now_us, Outbox& out) {
    pr::SensorFrame s{};
    if (pr::decode(f, s) != pr::RxStatus::kOk) {
      ++n_.sensor_rejected;
      return false;  // a frame that does not decode keeps no watchdog alive
    }
    ++n_.sensor_frames;
    if (have_sensor_) {
      const std::uint32_t delta = s.frame_counter - sensor_.frame_counter;
      if (delta == 0U) ++n_.sensor_repeated;
      if (delta > 1U) ++n_.sensor_lost;
      // A plant that starts again (counter back to 0) restarts the drive from standby.
      if (s.frame_counter == 0U && sensor_.frame_counter != 0U) app_.restart(out);
      if (delta == 0U) return false;  // never applied twice
    }
    last_io_us_ = now_us;  // only a valid, new SensorFrame refreshes the I/O watchdog
    advance_sim(s.time_ns, have_sensor_ && s.frame_counter != 0U);
    have_sensor_ = true;
    sensor_ = s;
    // Not started yet (or restarting after the plant started again): no answer
    // until the engine controller has enabled us, so a lockstep plant waits.
    const bool hold_for_start = app_.state() == pr::DriveState::kStandby && !app_.ready_to_start();
    const bool hold_for_tick = app_.state() == pr::DriveState::kRunning && lockstep() && !command_ready();
    if (hold_for_start || hold_for_tick) {
      pending_ = s;
      holding_ = true;
      hold_since_us_ = now_us;
      ++n_.held_for_command;
      return false;
    }
    return step(s, out);
  }

  // Lockstep: the FuelCommand this step needs has been accepted.
  bool command_ready() const {
    if (!lockstep() || wait_abandoned_) return true;
    return app_.fuel_commands_since_start() >= 1U + app_.slow_ticks_after_next_step();
  }

  // The one clock: real time follows the wall clock, lockstep the plant's
  // simulated time; both only forwards.
  void advance_wall(std::uint64_t now_us) {
    if (have_wall_ && !lockstep() && now_us > last_wall_us_) clock_us_ += now_us - last_wall_us_;
    if (!have_wall_ || now_us > last_wall_us_) last_wall_us_ = now_us;
    have_wall_ = true;
  }
  void advance_sim(std::uint64_t time_ns, bool same_run) {
    const std::uint64_t sim_us = time_ns / 1000U;
    if (lockstep() && same_run && sim_us > last_sim_us_) clock_us_ += sim_us - last_sim_us_;
    last_sim_us_ = sim_us;
  }

  bool step(const pr::SensorFrame& s, Outbox& out) {
    core::SensorInputs<float> in{};
    to_sensor_inputs(s, in);
    DutyCommand d{};
    const bool ran = app_.fast_step(in, 0U, clock_us_, out, d);
    send_pwm(d, s.frame_counter, out);  // the duties first: the plant waits for them
    TelemetrySnapshot t{};
    if (app_.take_telemetry(t)) send_telemetry(t, out);
    return ran;
  }

  void send_pwm(const DutyCommand& d, std::uint32_t answered, Outbox& out) {
    core::DriveOutput<float> o{};
    for (int i = 0; i < core::kPhases; ++i) o.duty[i] = d.duty[i];
    o.enable = d.enable;
    CanFrame pf{};
    pr::encode(to_pwm_command(o, pwm_counter_++, answered), pf);
    out.send(pf);
  }

  void send_pwm_off(Outbox& out) {
    if (!have_sensor_) return;  // GCOVR_EXCL_BR_LINE: defensive; callers run only while running, which needs a stepped SensorFrame
    DutyCommand off{};
    for (float& x : off.duty) x = 0.5F;
    off.enable = false;
    send_pwm(off, sensor_.frame_counter, out);
  }

  FirmwareApp app_{};
  HilLinkConfig cfg_{};
  HilLinkCounters n_{};
  pr::SensorFrame sensor_{};
  pr::SensorFrame pending_{};
  std::uint64_t clock_us_ = 0;
  std::uint64_t last_wall_us_ = 0;
  std::uint64_t last_sim_us_ = 0;
  std::uint64_t last_io_us_ = 0;     // wall clock of the last valid SensorFrame
  std::uint64_t hold_since_us_ = 0;  // wall clock at which the held frame came
  std::uint32_t pwm_counter_ = 0;
  bool have_sensor_ = false;
  bool have_wall_ = false;
  bool holding_ = false;
  bool wait_abandoned_ = false;
};

}  // namespace fuelpump::app
