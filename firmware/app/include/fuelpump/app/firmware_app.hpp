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
// Lockstep (DriveControl.lockstep): the plant owns time. A SensorFrame is held
// until the FuelCommand that the engine controller sends for it has arrived
// (one at the start, then one per slow-loop period, sent on the SensorFrame
// that ends the period), then the drive steps once and answers. E2E timeouts
// then run on the simulated time of the SensorFrames, so a lockstep run is
// deterministic however the host schedules the processes.
#include <cstdint>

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
  float overcurrent_trip_A = 90.0F;          // any phase: 1.5x the drive's 60 A limit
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
};

class FirmwareApp {
 public:
  void configure(const AppConfig& c) {
    cfg_ = c;
    state_ = pr::DriveState::kStandby;
  }

  pr::DriveState state() const { return state_; }
  std::uint8_t fault_flags() const { return faults_; }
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
    last_io_us_ = f.id == pr::kIdSensorFrame ? now_us : last_io_us_;
    if (f.id == pr::kIdSensorFrame) return on_sensor(f, now_us, out);
    const std::uint64_t t = command_time_us(now_us);
    const pr::CommandRx r = rx_.process(f, t);
    if (r.ok() && r.kind == pr::CommandKind::kFuel) {
      fuel_ = r.fuel;
      ++fuel_accepted_;
    } else if (r.ok() && r.kind == pr::CommandKind::kControl) {
      control_ = r.control;
      control_seen_ = true;
      if (r.control.fault_reset) overcurrent_latched_ = false;
    }
    // A SensorFrame held for its command may go now.
    if (holding_) {
      if (state_ != pr::DriveState::kRunning && ready_to_start()) {
        holding_ = false;
        // lockstep: the plant waits for this very frame; real time: it is old, start on the next
        if (control_.lockstep) return step_on(pending_, t, out);
      } else if (state_ == pr::DriveState::kRunning && command_ready()) {
        holding_ = false;
        return step_on(pending_, t, out);
      }
    }
    return false;
  }

  // Timeouts that no frame triggers (call every millisecond or so).
  void poll(std::uint64_t now_us, Outbox& out) {
    if (state_ == pr::DriveState::kRunning && !control_.lockstep && now_us - last_io_us_ > cfg_.io_timeout_us) {
      safe_stop(pr::kFaultSensorFrameLost, out);
    }
    if (state_ == pr::DriveState::kRunning && control_.lockstep && now_us - last_io_us_ > cfg_.io_timeout_us * 50U) {
      safe_stop(pr::kFaultSensorFrameLost, out);  // lockstep: the plant is gone (1 s wall clock by default)
    }
  }

 private:
  bool on_sensor(const CanFrame& f, std::uint64_t now_us, Outbox& out) {
    pr::SensorFrame s{};
    if (pr::decode(f, s) != pr::RxStatus::kOk) {
      ++n_.sensor_rejected;
      return false;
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
    have_sensor_ = true;
    sensor_ = s;
    sim_time_us_ = s.time_ns / 1000U;
    const std::uint64_t t = command_time_us(now_us);
    // Not started yet (or restarting after the plant started again): no answer
    // until the engine controller has enabled us, so a lockstep plant waits.
    const bool hold_for_start = state_ == pr::DriveState::kStandby && !ready_to_start();
    const bool hold_for_tick = state_ == pr::DriveState::kRunning && control_.lockstep && !command_ready();
    if (hold_for_start || hold_for_tick) {
      pending_ = s;
      holding_ = true;
      ++n_.held_for_command;
      return false;
    }
    return step_on(s, t, out);
  }

  bool ready_to_start() const {
    return control_seen_ && control_.enable && fuel_accepted_ > fuel_at_start_ && !overcurrent_latched_;
  }

  // Lockstep: the FuelCommand this step needs has been accepted.
  bool command_ready() const {
    if (!control_.lockstep) return true;
    const std::uint32_t n = cfg_.drive.slow_divider;
    const std::uint64_t next_tick = run_steps_ + 1U;  // the drive's tick count after this step
    const std::uint64_t ticks = next_tick / n;        // slow ticks up to and including this step
    return fuel_accepted_ >= fuel_at_start_ + 1U + ticks;
  }

  std::uint64_t command_time_us(std::uint64_t now_us) const { return control_.lockstep ? sim_time_us_ : now_us; }

  bool step_on(const pr::SensorFrame& s, std::uint64_t t_us, Outbox& out) {
    core::SensorInputs<float> in{};
    hal::to_sensor_inputs(s, in);
    const bool commands_ok = control_seen_ && control_.enable && !rx_.fuel_stale(t_us) && !rx_.control_stale(t_us);
    if (state_ != pr::DriveState::kRunning) {
      if (!commands_ok || overcurrent_latched_) {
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
    } else if (!commands_ok) {
      std::uint8_t why = 0;
      if (rx_.fuel_stale(t_us)) why |= pr::kFaultFuelCommandTimeout;
      if (rx_.control_stale(t_us) || !control_.enable) why |= pr::kFaultDriveControlTimeout;
      safe_stop(why, out);
      send_pwm_off(s, out);
      return false;
    }
    // Overcurrent: PWM off at once, latched until DriveControl asks for a fault reset.
    for (float i : in.i_phase_A) {
      if (i > cfg_.overcurrent_trip_A || i < -cfg_.overcurrent_trip_A) {
        safe_stop(pr::kFaultOverCurrent, out);
        overcurrent_latched_ = true;
        send_pwm_off(s, out);
        return false;
      }
    }
    const core::DriveCommand<float> cmd = hal::to_drive_command<float>(fuel_, true);
    drive_.step(in, cmd, out_);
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

  void safe_stop(std::uint8_t why, Outbox& out) {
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
    st.fault_flags = faults_;
    rx_.fill_status(st);
    if (pr::encode(st, sf)) out.send(sf);
  }

  void send_telemetry(const core::SensorInputs<float>& in, Outbox& out) {
    CanFrame f{};
    if (pr::encode(hal::to_telemetry_flow(drive_.telemetry(), in.flowmeter_m3_s), f)) out.send(f);
    if (pr::encode(hal::to_telemetry_currents(drive_.telemetry()), f)) out.send(f);
    pr::TelemetryStatus st{};
    st.state = state_;
    st.fault_flags = faults_;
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
  std::uint64_t sim_time_us_ = 0;
  std::uint64_t last_io_us_ = 0;
  std::uint32_t pwm_counter_ = 0;
  std::uint8_t faults_ = 0;
  bool control_seen_ = false;
  bool have_sensor_ = false;
  bool holding_ = false;
  bool stepped_ = false;
  bool overcurrent_latched_ = false;
};

}  // namespace fuelpump::app
