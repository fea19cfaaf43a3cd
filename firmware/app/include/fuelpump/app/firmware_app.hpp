#pragma once
// The firmware's application loop: bus frames in, bus frames out, the control
// core in between. Portable (no OS, no heap): the Linux process (firmware/linux)
// and, later, the STM32G474 image drive it with their own bus and clock.
//
// States (TelemetryStatus.state):
//   kStandby   no valid commands yet: SensorFrames are held, not answered (a
//              lockstep plant waits; the first frame then starts the drive).
//   kRunning   DriveControl enable and a fresh FuelCommand: the drive steps on
//              every SensorFrame and answers with a PwmCommand.
//   kSafeStop  a stated loss: FuelCommand or DriveControl stale (50 ms, E2E
//              timeout), DriveControl enable off, or the I/O link silent for
//              io_timeout_us. PWM disabled (enable = false) at once; the fault
//              flag says why. A phase current over overcurrent_trip_A stops
//              the same way and stays latched until DriveControl.fault_reset.
//              Recovery otherwise: automatic, as soon as the commands are
//              valid again and SensorFrames arrive: the drive restarts from the
//              next SensorFrame as if in steady state at the commanded flow
//              (Drive::reset_steady), and recoveries() counts it.
// Sensor gate (sensor_check.hpp): every sample is checked before it reaches the
// core. A value that is not finite or outside its signal range is a sensor
// fault; a bus voltage outside [vdc_min_V, vdc_max_V] is an under/overvoltage;
// a speed estimate above overspeed_rad_s is an overspeed; a duty that is not a
// number in [0, 1] is an output fault. Each is a safe stop with PWM off and its
// flag in telemetry; sensor, output, overcurrent and overspeed faults stay
// latched until DriveControl.fault_reset, bus faults clear when the bus is back.
// No duty that is not finite is ever sent.
// Lockstep (DriveControl.lockstep): the plant owns time. A SensorFrame is held
// until the FuelCommand that the engine controller sends for it has arrived
// (one at the start, then one per slow-loop period, sent on the SensorFrame
// that ends the period), then the drive steps once and answers. If no command
// comes for lockstep_command_grace_us of wall clock, the engine controller is
// taken as gone: the drive stops waiting, and the E2E timeouts (50 ms of
// simulated time) make the safe stop, with the command timeout as its reason.
// One time base for every stamp and every staleness test: the application's
// own clock, which advances with the wall clock in real time and with the
// SensorFrames' simulated time in lockstep (never backwards: a plant that
// starts again does not rewind it), so a switch of mode, a safe stop or a new
// run never leaves a command stamped in another time base.
#include <cstdint>

#include "fuelpump/app/sensor_check.hpp"
#include "fuelpump/core/drive.hpp"
#include "fuelpump/hal/can_frame.hpp"
#include "fuelpump/hal/firmware_link.hpp"
#include "fuelpump/protocol/codec.hpp"
#include "fuelpump/protocol/e2e.hpp"
#include "fuelpump/protocol/messages.hpp"

namespace fuelpump::app {

using hal::CanFrame;
namespace pr = fuelpump::protocol;

struct AppConfig {
  core::DriveConfig<float> drive{};  // controller is taken from DriveControl
  std::uint64_t io_timeout_us = 20000;       // SensorFrame silence before a safe stop (wall clock)
  std::uint32_t telemetry_every_steps = 200; // 10 ms at 20 kHz
  std::uint64_t lockstep_command_grace_us = 200000;  // wall clock a held frame waits for the engine controller
  SensorLimits limits{};
};

// Where the application's frames go. The Linux process sends them on its bus.
class Outbox {
 public:
  virtual ~Outbox() = default;
  virtual void send(const CanFrame& f) = 0;
};

struct AppCounters {
  std::uint64_t steps = 0;            // drive steps (PwmCommands with enable)
  std::uint64_t sensor_frames = 0;
  std::uint64_t sensor_lost = 0;      // counter jumps (frames missing)
  std::uint64_t sensor_repeated = 0;  // counter did not advance
  std::uint64_t sensor_rejected = 0;  // bad frame on the I/O link
  std::uint64_t safe_stops = 0;
  std::uint64_t recoveries = 0;
  std::uint64_t held_for_command = 0; // lockstep: SensorFrames that waited for their FuelCommand
  std::uint64_t command_wait_abandoned = 0;  // lockstep: waits given up (engine controller silent)
  std::uint64_t sensor_faults = 0;    // samples the sensor gate refused
  std::uint64_t output_faults = 0;    // steps whose duties were refused
};

class FirmwareApp {
 public:
  void configure(const AppConfig& c) {
    cfg_ = c;
    state_ = pr::DriveState::kStandby;
  }

  pr::DriveState state() const { return state_; }
  std::uint32_t fault_flags() const { return faults_; }  // FaultFlag | FaultFlagWide bits
  std::uint64_t clock_us() const { return clock_us_; }   // the one time base of every stamp
  const AppCounters& counters() const { return n_; }
  const pr::CommandReceiver& commands() const { return rx_; }
  const core::Drive<float>& drive() const { return drive_; }
  bool lockstep() const { return control_.lockstep; }
  // The last step's output (for logs); valid when last_step_ran().
  const core::DriveOutput<float>& last_output() const { return out_; }
  bool last_step_ran() const { return stepped_; }
  std::uint32_t last_sensor_counter() const { return sensor_.frame_counter; }

  // Every received frame. now_us: the local monotonic clock (wall clock).
  // Returns true when a drive step ran (last_output() is new).
  bool on_frame(const CanFrame& f, std::uint64_t now_us, Outbox& out) {
    stepped_ = false;
    advance_wall(now_us);
    if (f.id == pr::kIdSensorFrame) return on_sensor(f, now_us, out);
    const pr::CommandRx r = rx_.process(f, clock_us_);
    if (r.ok() && r.kind == pr::CommandKind::kFuel) {
      fuel_ = r.fuel;
      ++fuel_accepted_;
      command_wait_abandoned_ = false;  // the engine controller is back: lockstep waits again
    } else if (r.ok() && r.kind == pr::CommandKind::kControl) {
      control_ = r.control;
      control_seen_ = true;
      if (r.control.fault_reset) latched_ = 0;
    }
    // A SensorFrame held for its command may go now.
    if (holding_) {
      if (state_ != pr::DriveState::kRunning && ready_to_start()) {
        holding_ = false;
        // lockstep: the plant waits for this very frame; real time: it is old, start on the next
        if (control_.lockstep) return step_on(pending_, out);
      } else if (state_ == pr::DriveState::kRunning && command_ready()) {
        holding_ = false;
        return step_on(pending_, out);
      }
    }
    return false;
  }

  // Timeouts that no frame triggers (call every millisecond or so). Returns
  // true when a drive step ran (a held lockstep frame released).
  bool poll(std::uint64_t now_us, Outbox& out) {
    stepped_ = false;
    advance_wall(now_us);
    if (state_ != pr::DriveState::kRunning) return false;
    const std::uint64_t io_timeout_us = control_.lockstep ? cfg_.io_timeout_us * 50U : cfg_.io_timeout_us;
    if (now_us - last_io_us_ > io_timeout_us) {  // lockstep: the plant is gone (1 s wall clock by default)
      safe_stop(pr::kFaultSensorFrameLost, out);
      if (!control_.lockstep && have_sensor_) send_pwm_off(sensor_, out);
      return false;
    }
    if (holding_ && control_.lockstep && now_us - hold_since_us_ > cfg_.lockstep_command_grace_us) {
      // The engine controller is silent: stop waiting; its commands now age in
      // simulated time and time out like any other.
      command_wait_abandoned_ = true;
      ++n_.command_wait_abandoned;
      holding_ = false;
      return step_on(pending_, out);
    }
    const std::uint32_t why = command_faults();
    if (why != 0U) {
      safe_stop(why, out);
      if (!control_.lockstep && have_sensor_) send_pwm_off(sensor_, out);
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
      if (s.frame_counter == 0U && sensor_.frame_counter != 0U) {
        safe_stop(pr::kFaultSensorFrameLost, out);
        state_ = pr::DriveState::kStandby;
      }
      if (delta == 0U) return false;  // never applied twice
    }
    last_io_us_ = now_us;  // only a valid, new SensorFrame refreshes the I/O watchdog
    advance_sim(s.time_ns, have_sensor_ && s.frame_counter != 0U);
    have_sensor_ = true;
    sensor_ = s;
    // Not started yet (or restarting after the plant started again): no answer
    // until the engine controller has enabled us, so a lockstep plant waits.
    const bool hold_for_start = state_ == pr::DriveState::kStandby && !ready_to_start();
    const bool hold_for_tick = state_ == pr::DriveState::kRunning && control_.lockstep && !command_ready();
    if (hold_for_start || hold_for_tick) {
      pending_ = s;
      holding_ = true;
      hold_since_us_ = now_us;
      ++n_.held_for_command;
      return false;
    }
    return step_on(s, out);
  }

  // The one clock: real time follows the wall clock, lockstep the plant's
  // simulated time; both only forwards.
  void advance_wall(std::uint64_t now_us) {
    if (have_wall_ && !control_.lockstep && now_us > last_wall_us_) clock_us_ += now_us - last_wall_us_;
    if (!have_wall_ || now_us > last_wall_us_) last_wall_us_ = now_us;
    have_wall_ = true;
  }
  void advance_sim(std::uint64_t time_ns, bool same_run) {
    const std::uint64_t sim_us = time_ns / 1000U;
    if (control_.lockstep && same_run && sim_us > last_sim_us_) clock_us_ += sim_us - last_sim_us_;
    last_sim_us_ = sim_us;
  }

  std::uint32_t command_faults() const {
    std::uint32_t why = 0;
    if (rx_.fuel_stale(clock_us_)) why |= pr::kFaultFuelCommandTimeout;
    if (rx_.control_stale(clock_us_) || !control_seen_ || !control_.enable) why |= pr::kFaultDriveControlTimeout;
    return why;
  }

  bool ready_to_start() const {
    return control_seen_ && control_.enable && fuel_accepted_ > fuel_at_start_ && latched_ == 0U;
  }

  // Lockstep: the FuelCommand this step needs has been accepted.
  bool command_ready() const {
    if (!control_.lockstep || command_wait_abandoned_) return true;
    const std::uint32_t n = cfg_.drive.slow_divider;
    const std::uint64_t next_tick = run_steps_ + 1U;  // the drive's tick count after this step
    const std::uint64_t ticks = next_tick / n;        // slow ticks up to and including this step
    return fuel_accepted_ >= fuel_at_start_ + 1U + ticks;
  }

  bool step_on(const pr::SensorFrame& s, Outbox& out) {
    core::SensorInputs<float> in{};
    hal::to_sensor_inputs(s, in);
    const std::uint32_t sample_faults = check_sensor(in, cfg_.limits);
    if (sample_faults != 0U) ++n_.sensor_faults;
    constexpr std::uint32_t kLatching = pr::kFaultSensorInvalid | pr::kFaultOverCurrent;
    if (state_ != pr::DriveState::kRunning) {
      faults_ |= sample_faults;  // raised in telemetry even before a start
      latched_ |= sample_faults & kLatching;
      if (command_faults() != 0U || latched_ != 0U || sample_faults != 0U) {
        send_pwm_off(s, out);
        return false;
      }
      core::DriveConfig<float> dc = cfg_.drive;
      dc.controller = hal::to_controller_kind(control_.controller);
      drive_.configure(dc);
      drive_.reset_steady(hal::to_drive_command<float>(fuel_, true).flow_at_horizon_m3_s, in);
      if (n_.safe_stops > 0U) ++n_.recoveries;
      state_ = pr::DriveState::kRunning;
      faults_ = 0;
      run_steps_ = 0;
      fuel_at_start_ = fuel_accepted_ - 1U;  // the command the start used counts as the first
    } else if (const std::uint32_t why = command_faults(); why != 0U) {
      safe_stop(why, out);
      send_pwm_off(s, out);
      return false;
    }
    // A bad sample never reaches the core: PWM off at once.
    if (sample_faults != 0U) {
      latched_ |= sample_faults & kLatching;
      safe_stop(sample_faults, out);
      send_pwm_off(s, out);
      return false;
    }
    const core::DriveCommand<float> cmd = hal::to_drive_command<float>(fuel_, true);
    drive_.step(in, cmd, out_);
    // Overspeed (the speed estimate) and the duties themselves, before any is sent.
    std::uint32_t after = 0;
    if (!within(drive_.telemetry().omega_rad_s, -cfg_.limits.overspeed_rad_s, cfg_.limits.overspeed_rad_s)) {
      after |= pr::kFaultOverSpeed;
    }
    if (!duties_valid(out_)) {
      after |= pr::kFaultOutputInvalid;
      ++n_.output_faults;
    }
    if (after != 0U) {
      latched_ |= after;
      safe_stop(after, out);
      send_pwm_off(s, out);
      return false;
    }
    ++run_steps_;
    ++n_.steps;
    stepped_ = true;
    CanFrame pf{};
    pr::encode(hal::to_pwm_command(out_, pwm_counter_++, s.frame_counter), pf);
    out.send(pf);
    if (run_steps_ % cfg_.telemetry_every_steps == 0U) send_telemetry(in, out);
    return true;
  }

  void send_pwm_off(const pr::SensorFrame& s, Outbox& out) {
    core::DriveOutput<float> off{};
    for (float& d : off.duty) d = 0.5F;
    off.enable = false;
    CanFrame pf{};
    pr::encode(hal::to_pwm_command(off, pwm_counter_++, s.frame_counter), pf);
    out.send(pf);
  }

  void safe_stop(std::uint32_t why, Outbox& out) {
    if (state_ != pr::DriveState::kRunning) return;
    state_ = pr::DriveState::kSafeStop;
    faults_ |= why;
    ++n_.safe_stops;
    rx_.reset();
    fuel_accepted_ = 0;
    fuel_at_start_ = 0;
    control_seen_ = false;
    control_ = pr::DriveControl{};
    CanFrame sf{};
    pr::TelemetryStatus st{};
    st.state = state_;
    st.fault_flags = static_cast<std::uint8_t>(faults_ & 0xFFU);
    rx_.fill_status(st);
    if (pr::encode(st, sf)) out.send(sf);
  }

  void send_telemetry(const core::SensorInputs<float>& in, Outbox& out) {
    CanFrame f{};
    if (pr::encode(hal::to_telemetry_flow(drive_.telemetry(), in.flowmeter_m3_s), f)) out.send(f);
    if (pr::encode(hal::to_telemetry_currents(drive_.telemetry()), f)) out.send(f);
    pr::TelemetryStatus st{};
    st.state = state_;
    st.fault_flags = static_cast<std::uint8_t>(faults_ & 0xFFU);
    st.overrun_count = 0;
    rx_.fill_status(st);
    if (pr::encode(st, f)) out.send(f);
  }

  AppConfig cfg_{};
  core::Drive<float> drive_{};
  core::DriveOutput<float> out_{};
  pr::CommandReceiver rx_{};
  pr::FuelCommand fuel_{};
  pr::DriveControl control_{};
  pr::SensorFrame sensor_{};
  pr::SensorFrame pending_{};
  pr::DriveState state_ = pr::DriveState::kInit;
  AppCounters n_{};
  std::uint64_t fuel_accepted_ = 0;
  std::uint64_t fuel_at_start_ = 0;
  std::uint64_t run_steps_ = 0;
  std::uint64_t clock_us_ = 0;       // the one time base (see the top of this file)
  std::uint64_t last_wall_us_ = 0;
  std::uint64_t last_sim_us_ = 0;
  std::uint64_t last_io_us_ = 0;     // wall clock of the last valid SensorFrame
  std::uint64_t hold_since_us_ = 0;  // wall clock at which the held frame came
  std::uint32_t pwm_counter_ = 0;
  std::uint32_t faults_ = 0;         // FaultFlag | FaultFlagWide
  std::uint32_t latched_ = 0;        // faults that only DriveControl.fault_reset clears
  bool control_seen_ = false;
  bool have_sensor_ = false;
  bool have_wall_ = false;
  bool holding_ = false;
  bool stepped_ = false;
  bool command_wait_abandoned_ = false;
};

}  // namespace fuelpump::app
