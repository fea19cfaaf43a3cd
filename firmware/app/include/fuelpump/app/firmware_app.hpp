#pragma once
// The one application of the pump drive, the same on every board (the Linux
// process, the Cortex-M image under QEMU, the STM32G474). It meets the hardware
// only through what a board hands it:
//   fast_step()   once per PWM period, with that period's sensor sample (six
//                 phase currents, angle, Vdc, flowmeter) and the board's own
//                 faults; it writes the duties and the enable the board applies
//                 (PWM unit registers, or a PwmCommand frame in HIL);
//   on_command()  every FuelCommand / DriveControl frame of the command link,
//                 through the E2E receiver (rejections counted per reason);
//   poll()        timeouts that no sample triggers;
//   Outbox        the frames the application sends (TelemetryStatus on every
//                 safe stop);
//   take_telemetry()  every telemetry_every_steps periods the fast step keeps a
//                 snapshot (a copy, cheap); the board hands it to
//                 send_telemetry() where encoding may take its time (the
//                 MCU's main loop: the codec's scaling is double precision,
//                 about 10k instructions on an M4F, more than a period);
//   now_us        one clock for every call, the board's (see below).
// No OS, no heap, no exceptions, no per-target code.
//
// States (TelemetryStatus.state):
//   kStandby   no valid commands yet: duties off.
//   kRunning   DriveControl enable and a fresh FuelCommand: the drive steps on
//              every sample.
//   kSafeStop  a stated loss or fault: PWM off (enable = false) at once, the
//              fault flag says why. FuelCommand or DriveControl stale (50 ms,
//              E2E timeout), DriveControl enable off, the sample stream lost
//              (the board says so), or a fault of the sensor gate below.
// Start rule (every board): from standby or safe stop, the drive starts on the
// first sample after a DriveControl with enable and a FuelCommand newer than the
// stop have been accepted, and no latched fault is left. It starts as if in
// steady state at the commanded flow (Drive::reset_steady); recoveries() counts
// the starts after a stop.
// Sensor gate (sensor_check.hpp): every sample is checked before it reaches the
// core. A value that is not finite or outside its signal range is a sensor
// fault; a bus voltage outside [vdc_min_V, vdc_max_V] is an under/overvoltage;
// a phase current beyond overcurrent_trip_A an overcurrent; a speed estimate
// above overspeed_rad_s an overspeed; a duty that is not a number in [0, 1] an
// output fault; a board fault (ADC, offsets) a sensor fault. Each is a safe
// stop with PWM off and its flag in telemetry; all but the bus faults and a
// sensor not ready yet (the board's kFaultSensorNotReady: the encoder index not
// passed) stay latched until DriveControl.fault_reset; those clear by themselves.
// No duty that is not finite is ever handed to a board.
// The clock: microseconds of one monotonic time base, the board's. On the MCU
// the PWM period count; in HIL real time the wall clock; in HIL lockstep the
// plant's simulated time (hil_io_link.hpp keeps it). Command stamps and every
// staleness test use it, so no stamp from another time base is ever judged.
#include <cstdint>
#include <cstring>

#include "fuelpump/app/arith_drive.hpp"
#include "fuelpump/app/fault_monitor.hpp"
#include "fuelpump/app/protocol_link.hpp"
#include "fuelpump/app/sensor_check.hpp"
#include "fuelpump/core/drive.hpp"
#include "fuelpump/hal/can_frame.hpp"
#include "fuelpump/protocol/codec.hpp"
#include "fuelpump/protocol/e2e.hpp"
#include "fuelpump/protocol/messages.hpp"

namespace fuelpump::app {

using hal::CanFrame;
namespace pr = fuelpump::protocol;

struct AppConfig {
  core::DriveConfig<float> drive{};          // controller is taken from DriveControl
  std::uint32_t telemetry_every_steps = 200; // 10 ms at 20 kHz
  SensorLimits limits{};                     // one set of limits for every board
  Arith arith = Arith::kFloat;               // the core's arithmetic (arith_drive.hpp)
  FaultMonitorLimits monitor{};              // the fault table's multi-sample checks (fault_monitor.hpp)
};

// Where the application's frames go (the board's bus: SocketCAN, UDP, FDCAN, a UART).
class Outbox {
 public:
  virtual ~Outbox() = default;
  virtual void send(const CanFrame& f) = 0;
};

// Telemetry of one period, as the fast step saw it: encoded and sent by
// send_telemetry() wherever the board can afford it.
struct TelemetrySnapshot {
  core::DriveTelemetry<float> drive;
  float flowmeter_m3_s;
  pr::TelemetryStatus status;
  pr::TelemetryFaults faults;
};

// TelemetryFlow, TelemetryCurrents, TelemetryStatus of one snapshot.
inline void send_telemetry(const TelemetrySnapshot& s, Outbox& out) {
  CanFrame f{};
  if (pr::encode(to_telemetry_flow(s.drive, s.flowmeter_m3_s), f)) out.send(f);
  if (pr::encode(to_telemetry_currents(s.drive), f)) out.send(f);
  if (pr::encode(s.status, f)) out.send(f);
  if (pr::encode(s.faults, f)) out.send(f);
}

// What the board applies for one period.
struct DutyCommand {
  float duty[core::kPhases];
  bool enable;
};

struct AppCounters {
  std::uint64_t steps = 0;          // drive steps (duties with enable)
  std::uint64_t safe_stops = 0;
  std::uint64_t recoveries = 0;
  std::uint64_t sensor_faults = 0;  // samples the sensor gate refused
  std::uint64_t output_faults = 0;  // steps whose duties were refused
};

class FirmwareApp {
 public:
  void configure(const AppConfig& c) {
    cfg_ = c;
    cfg_.monitor.pole_pairs = c.drive.motor.pole_pairs;
    cfg_.monitor.pwm_period_s = c.drive.pwm_period_s;
    monitor_.configure(cfg_.monitor, cfg_.drive.slow_divider);
    gate_limits_ = normalized(cfg_.limits);
    state_ = pr::DriveState::kStandby;
  }

  pr::DriveState state() const { return state_; }
  std::uint32_t fault_flags() const { return faults_; }  // FaultFlag | FaultFlagWide bits
  // The fault bits of the last sample alone (faults_ keeps every bit since the start).
  std::uint32_t active_faults() const { return active_; }
  const FaultMonitor& monitor() const { return monitor_; }
  const AppCounters& counters() const { return n_; }
  const pr::CommandReceiver& commands() const { return rx_; }
  const ArithDrive& drive() const { return drive_; }
  const AppConfig& config() const { return cfg_; }
  const pr::DriveControl& control() const { return control_; }
  // The last fast step's output (for logs); valid when last_step_ran().
  const core::DriveOutput<float>& last_output() const { return out_; }
  const core::DriveCommand<float>& last_command() const { return cmd_; }
  bool last_step_ran() const { return stepped_; }
  // For a board that paces the steps on the commands (HIL lockstep).
  std::uint64_t run_steps() const { return run_steps_; }                      // steps since the start
  // Slow-loop ticks the drive will have run once the next step is done (the
  // drive's slow loop runs at the tail of every slow_divider-th step).
  std::uint64_t slow_ticks_after_next_step() const {
    return slow_ticks_ + (tick_in_period_ + 1U == cfg_.drive.slow_divider ? 1U : 0U);
  }
  std::uint64_t fuel_commands_since_start() const { return fuel_accepted_ - fuel_at_start_; }
  bool ready_to_start() const {
    return control_seen_ && control_.enable && fuel_accepted_ > fuel_at_start_ && latched_ == 0U;
  }

  // Every frame of the command link (FuelCommand, DriveControl; anything else
  // is counted as an unknown id).
  void on_command(const CanFrame& f, std::uint64_t now_us) {
    const pr::CommandRx r = rx_.process(f, now_us);
    command_since_step_ = true;  // the next fast step judges the command link at once
    if (r.ok() && r.kind == pr::CommandKind::kFuel) {
      fuel_ = r.fuel;
      cmd_ = to_drive_command<float>(fuel_, true);  // converted once here, not every period
      ++fuel_accepted_;
    } else if (r.ok() && r.kind == pr::CommandKind::kControl) {
      control_ = r.control;
      control_seen_ = true;
      if (r.control.fault_reset) {
        latched_ = 0;
        monitor_.clear();
      }
    }
  }

  // One PWM period. board_faults: the board's own sample faults (FaultFlag /
  // FaultFlagWide bits, 0 when none). Returns true when the drive stepped
  // (duties.enable); otherwise duties are off (0.5, enable false).
  bool fast_step(const core::SensorInputs<float>& in, std::uint32_t board_faults, std::uint64_t now_us,
                 Outbox& out, DutyCommand& duties) {
    const bool ok = step_or_stop(in, board_faults, now_us, out, duties);
    if (!ok) set_off(duties);  // step_or_stop writes duties only when it stepped
    return ok;
  }

  // The telemetry the last fast steps have due, once: true and the snapshot when
  // there is one (a copy: call it in the fast step's context).
  bool take_telemetry(TelemetrySnapshot& s) {
    if (!telemetry_due_) return false;
    s = telemetry_;
    telemetry_due_ = false;
    return true;
  }

  // Command timeouts that no sample triggers (call every millisecond or so).
  // Returns true when it stopped the drive: the board turns the PWM off now.
  bool poll(std::uint64_t now_us, Outbox& out) {
    if (state_ != pr::DriveState::kRunning) return false;
    const std::uint32_t why = command_faults(now_us);
    if (why == 0U) return false;
    safe_stop(why, out);
    return true;
  }

  // The board lost its sample stream (HIL: SensorFrames silent; MCU: the ADC
  // stopped). Returns true when it stopped the drive.
  bool sample_stream_lost(Outbox& out) {
    if (state_ != pr::DriveState::kRunning) return false;
    safe_stop(pr::kFaultSensorFrameLost, out);
    return true;
  }

  // The sample source started again from its beginning (HIL: a new plant run):
  // stop, and wait for commands as after power-up.
  void restart(Outbox& out) {
    safe_stop(pr::kFaultSensorFrameLost, out);
    state_ = pr::DriveState::kStandby;
  }

 private:
  // The latched faults, per flag word (TelemetryStatus' byte, then the wide bits),
  // each combined within its own enumeration.
  static constexpr std::uint32_t kLatchingStatus = pr::kFaultOverCurrent | pr::kFaultOverSpeed;
  static constexpr std::uint32_t kLatchingWide =
      pr::kFaultSensorInvalid | pr::kFaultOutputInvalid | pr::kFaultCurrentSensor | pr::kFaultAngleSensor;
  static constexpr std::uint32_t kLatching = kLatchingStatus | kLatchingWide;

  // The fault monitor on a sample the gate passed (fault_monitor.hpp): true when
  // it stopped the drive (current sensor, angle sensor, a second open phase:
  // latched); degradations (flowmeter, one open phase) and the bus-transient
  // warning are raised and the drive carries on, the open phase in the core's
  // five-phase mode.
  bool fault_hook(const core::SensorInputs<float>& in, std::uint32_t gate_faults, Outbox& out) {
    const float omega_est = drive_.omega_rad_s();
    const float omega_ref = drive_.omega_ref_rad_s();
    std::uint32_t watched = monitor_.check(in, omega_est, omega_ref) | (gate_faults & pr::kFaultFlowmeter);
    // the checks that do not need the PWM rate, at the drive's slow tick (this step's)
    if (tick_in_period_ + 1U == cfg_.drive.slow_divider) {
      watched |= monitor_.check_slow(in, omega_est, omega_ref, flow_map_);
      if (monitor_.open_phase() >= 0) watched |= pr::kFaultOpenPhase;
      if (monitor_.flowmeter_failed()) watched |= pr::kFaultFlowmeter;
    }
    active_ |= watched;
    std::uint32_t stop = watched & (pr::kFaultCurrentSensor | pr::kFaultAngleSensor);
    if (monitor_.second_open_phase()) stop |= pr::kFaultOpenPhase;
    // an open phase the drive cannot ride through (a core without a five-phase mode; both have one)
    if (monitor_.open_phase() != drive_.open_phase() && !drive_.set_open_phase(monitor_.open_phase())) {
      stop |= pr::kFaultOpenPhase;  // GCOVR_EXCL_LINE: unreachable today (ArithDrive::set_open_phase is true for both cores)
    }
    if (stop != 0U) {
      latched_ |= stop;
      safe_stop(stop | watched, out);
      return true;
    }
    faults_ |= watched;
    return false;
  }

  // fast_step's work: true and the duties when the drive stepped; false (duties
  // untouched, fast_step turns them off) otherwise.
  bool step_or_stop(const core::SensorInputs<float>& in, std::uint32_t board_faults, std::uint64_t now_us,
                    Outbox& out, DutyCommand& duties) {
    stepped_ = false;
    const std::uint32_t gate_faults = check_sensor_normalized(in, gate_limits_) | board_faults;
    active_ = gate_faults;
    // a bad flowmeter alone never stops the drive (fault table: degrade, keep delivering)
    const std::uint32_t sample_faults = gate_faults & ~static_cast<std::uint32_t>(pr::kFaultFlowmeter);
    if (sample_faults != 0U) ++n_.sensor_faults;
    if (state_ != pr::DriveState::kRunning) {
      faults_ |= sample_faults;  // raised in telemetry even before a start
      latched_ |= sample_faults & kLatching;
      if (command_faults(now_us) != 0U || latched_ != 0U || sample_faults != 0U) return false;
      start(in);
    } else if (command_since_step_ || tick_in_period_ + 1U == cfg_.drive.slow_divider) {
      // the command link while running: on a period with a command frame (enable
      // off stops at once) and at every slow tick (a 50 ms timeout does not need
      // the PWM rate: found within one slow period, 0.5 ms, of expiring)
      if (const std::uint32_t why = command_faults(now_us); why != 0U) {
        command_since_step_ = false;
        safe_stop(why, out);
        return false;
      }
    }
    command_since_step_ = false;
    if (sample_faults != 0U) {  // a bad sample never reaches the core
      latched_ |= sample_faults & kLatching;
      safe_stop(sample_faults, out);
      return false;
    }
    if (fault_hook(in, gate_faults, out)) return false;
    drive_.step(in, cmd_, out_);
    std::uint32_t after = 0;  // overspeed (the estimate) and the duties themselves, before any is applied
    if (!within(drive_.omega_rad_s(), -cfg_.limits.overspeed_rad_s, cfg_.limits.overspeed_rad_s)) {
      after |= pr::kFaultOverSpeed;
    }
    if (!duties_valid(out_)) {
      after |= pr::kFaultOutputInvalid;
      ++n_.output_faults;
    }
    if (after != 0U) {
      latched_ |= after;
      safe_stop(after, out);
      return false;
    }
    ++run_steps_;
    ++n_.steps;
    if (++tick_in_period_ == cfg_.drive.slow_divider) {  // counters, not a 64-bit modulo: no division on the MCU
      tick_in_period_ = 0;
      ++slow_ticks_;
    }
    stepped_ = true;
    static_assert(sizeof duties.duty == sizeof out_.duty, "six float duties");
    std::memcpy(duties.duty, &out_.duty[0], sizeof duties.duty);
    duties.enable = true;
    if (++since_telemetry_ == cfg_.telemetry_every_steps) {
      since_telemetry_ = 0;
      // a failed flowmeter's reading is not sent on (the fault flag says why it is 0)
      const float metered = monitor_.flowmeter_failed() ? 0.0F : in.flowmeter_m3_s;
      telemetry_ = TelemetrySnapshot{drive_.telemetry(), metered, status(), fault_status()};
      telemetry_due_ = true;
    }
    return true;
  }

  static void set_off(DutyCommand& d) {
    for (float& x : d.duty) x = 0.5F;
    d.enable = false;
  }

  std::uint32_t command_faults(std::uint64_t now_us) const {
    std::uint32_t why = 0;
    if (rx_.fuel_stale(now_us)) why |= pr::kFaultFuelCommandTimeout;
    if (rx_.control_stale(now_us) || !control_seen_ || !control_.enable) why |= pr::kFaultDriveControlTimeout;
    return why;
  }

  void start(const core::SensorInputs<float>& in) {
    core::DriveConfig<float> dc = cfg_.drive;
    dc.controller = to_controller_kind(control_.controller);
    drive_.configure(dc, cfg_.arith);
    drive_.reset_steady(cmd_.flow_at_horizon_m3_s, in);
    flow_map_ = core::FlowToSpeed<float>(dc.pump);
    monitor_.restart(in);
    (void)drive_.set_open_phase(monitor_.open_phase());  // a phase found open before the stop is still open
                                                         // (fixed core: refused; the next sample stops again)
    if (n_.safe_stops > 0U) ++n_.recoveries;
    state_ = pr::DriveState::kRunning;
    faults_ = 0;
    run_steps_ = 0;
    slow_ticks_ = 0;
    tick_in_period_ = 0;
    since_telemetry_ = 0;
    fuel_at_start_ = fuel_accepted_ - 1U;  // the command the start used counts as the first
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
    if (pr::encode(status(), sf)) out.send(sf);
    if (pr::encode(fault_status(), sf)) out.send(sf);
  }

  pr::TelemetryFaults fault_status() const {
    pr::TelemetryFaults tf{};
    tf.fault_flags = faults_;
    tf.active_flags = active_ & 0xFFFFFFU;
    tf.open_phase = static_cast<std::uint8_t>(monitor_.open_phase() + 1);
    return tf;
  }

  pr::TelemetryStatus status() const {
    pr::TelemetryStatus st{};
    st.state = state_;
    st.fault_flags = static_cast<std::uint8_t>(faults_ & 0xFFU);
    st.overrun_count = 0;
    rx_.fill_status(st);
    return st;
  }


  AppConfig cfg_{};
  ArithDrive drive_{};
  core::DriveOutput<float> out_{};
  core::DriveCommand<float> cmd_{};
  pr::CommandReceiver rx_{};
  bool command_since_step_ = false;    // on_command since the last fast step
  FaultMonitor monitor_{};
  SensorLimits gate_limits_ = normalized(SensorLimits{});  // cfg_.limits, normalized() (configure)
  core::FlowToSpeed<float> flow_map_{};
  std::uint32_t active_ = 0;   // fault bits of the last sample
  pr::FuelCommand fuel_{};
  pr::DriveControl control_{};
  pr::DriveState state_ = pr::DriveState::kInit;
  AppCounters n_{};
  std::uint64_t fuel_accepted_ = 0;
  std::uint64_t fuel_at_start_ = 0;
  std::uint64_t run_steps_ = 0;
  std::uint64_t slow_ticks_ = 0;       // slow-loop ticks since the start
  std::uint32_t tick_in_period_ = 0;   // steps into the current slow period
  std::uint32_t since_telemetry_ = 0;  // steps since the last telemetry
  TelemetrySnapshot telemetry_{};
  bool telemetry_due_ = false;
  std::uint32_t faults_ = 0;   // FaultFlag | FaultFlagWide
  std::uint32_t latched_ = 0;  // faults that only DriveControl.fault_reset clears
  bool control_seen_ = false;
  bool stepped_ = false;
};

}  // namespace fuelpump::app
