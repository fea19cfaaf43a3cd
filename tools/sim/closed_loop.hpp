#pragma once
// One closed-loop run in one process: the firmware application (the float32
// control core behind its supervisor, firmware/app) against the double-precision
// plant emulator, lockstep at the PWM rate. The HIL over the bus reproduces
// exactly this loop with the two sides in two processes.
#include <cmath>
#include <functional>
#include <optional>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "fuelpump/core/drive.hpp"
#include "fuelpump/design/preview_design.hpp"
#include "fuelpump/plant/plant.hpp"
#include "metrics.hpp"
#include "fuelpump/app/sensor_check.hpp"
#include "fuelpump/app/step_record.hpp"
#include "fuelpump/rig/plant_record.hpp"
#include "fuelpump/rig/scenario.hpp"

namespace fuelpump::app {
class FirmwareApp;
}

namespace fuelpump::sim {

using Scalar = float;  // the firmware's arithmetic

// Called once per PWM period with what the firmware saw and answered (PIL
// traces, HIL comparisons). Never called when empty.
using StepObserver = std::function<void(const core::SensorInputs<Scalar>&, const core::DriveCommand<Scalar>&,
                                        const core::DriveOutput<Scalar>&, const core::DriveTelemetry<Scalar>&)>;

// The run cannot go on for a reason of its inputs (the scenario's plant out of the
// plant's parameter ranges, or the plant state diverging): a bad input, not a bug.
class BadRunInput : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct RunOptions {
  core::ControllerKind controller = core::ControllerKind::kPasmc;
  app::Arith arith = app::Arith::kFloat;  // the firmware core's arithmetic (--arith)
  double preview_ms = 2.0;               // l_y
  design::DesignSpec design{};           // weights; slow period and preview set from the drive
  core::DriveConfig<Scalar> drive{};     // everything else of the firmware
  plant::PlantParams plant{};            // nominal plant; scenario errors are applied on top
  float overspeed_rad_s = app::SensorLimits{}.overspeed_rad_s;  // the application's trip (--set overspeed_rpm)
  StepObserver on_step{};
  // Called once per PWM period after the firmware's step, before the plant's
  // (fault tests: the application's state and faults beside the true plant).
  std::function<void(const app::FirmwareApp&, const plant::Plant&)> on_period{};
  // Streaming: each row is written here as the run goes (write_trace_csv's format),
  // and with keep_rows = false RunResult::rows stays empty, so memory does not grow
  // with the run length (the metrics are running sums, RunMetrics). With neither a
  // trace_csv nor keep_rows no row is built at all: the metrics take the few plant
  // and firmware fields they need straight from the state.
  std::ostream* trace_csv = nullptr;
  bool keep_rows = true;
};

// One row per PWM period.
struct TraceRow {
  double t_s;
  double flow_cmd_m3_s, flow_shaped_m3_s, flowmeter_m3_s, flow_m3_s;
  double omega_rad_s, omega_est_rad_s, omega_ref_rad_s;
  double id_A, iq_A, ix_A, iy_A, id_ref_A;
  double ud_V, uq_V, u_dq_cmd_V, u_limit_V;
  bool voltage_limited;
  double Po_Pa, TL_Nm, Te_Nm;
  double ym_omega_rad_s, s2, eps2, gam2;  // PASMC internals (zero for the others)
  double duty[6];
};

struct RunResult {
  std::vector<TraceRow> rows;
  Metrics metrics;
  design::DesignResult design;
  // Overshoot of the flowmeter output averaged over one gear-mesh period at
  // the step's target speed: the step response without the steady flow
  // ripple (which the plain overshoot_pct includes). Null without a step.
  std::optional<double> ripple_free_overshoot_pct;
  std::uint64_t duty_clamps = 0;
  double max_abs_current_A = 0.0;  // largest phase current amplitude |i_dq|
  std::uint64_t safe_stops = 0;    // the application's safe stops (0 in a nominal run)
  std::uint32_t fault_flags = 0;   // the application's fault flags at the end (FaultFlag | FaultFlagWide)
  app::Arith arith = app::Arith::kFloat;
  // --arith fixed: the fixed drive's arithmetic events per stage at the end of the run,
  // and those of its float boundary (sensor samples, commands); empty for float.
  std::optional<core::fixed::FixedDriveCounters> fixed_counters;
  std::optional<core::fixed::SatCounter> fixed_boundary_counter;
};

// The plant's side of one row (what the plant emulator knows: rig::PlantRecord,
// fuelpump/rig/plant_record.hpp), and the firmware's side (what the drive knows:
// fw::StepRecord, fuelpump/app/step_record.hpp, the record of the firmware's step
// log). The in-process loop and the HIL report (which gets the two from two
// processes) build rows from the same two.
TraceRow make_row(const PlantRecord& p, const fw::StepRecord& f, double flow_cmd_m3_s, double flow_shaped_m3_s);

// The metrics' reference: the exact first-order response of the raw command
// held over each PWM period (sampled at the period's start).
class ShapedReference {
 public:
  ShapedReference(double start_m3_s, double period_s, double time_constant_s)
      : value_(start_m3_s), pole_(core::exp_of(-period_s / time_constant_s)) {}  // libm-free: same bits anywhere
  double value() const { return value_; }
  void advance(double raw_m3_s) { value_ = pole_ * value_ + (1.0 - pole_) * raw_m3_s; }

 private:
  double value_;
  double pole_;
};

// Metrics, peak current and ripple-free overshoot of the rows of a run (RunMetrics
// over res.rows: the in-process loop's figures bit for bit).
void finish_result(RunResult& res, const Scenario& sc, const plant::PlantParams& pp);

// The plant of a scenario: the options' nominal plant with the scenario's errors.
plant::PlantParams scenario_plant(const Scenario& sc, const RunOptions& opt, const core::DriveConfig<Scalar>& cfg);

const char* controller_name(core::ControllerKind k);
app::Arith parse_arith(const std::string& name);  // "float" | "fixed"; throws std::invalid_argument
core::ControllerKind parse_controller(const std::string& name);  // throws std::invalid_argument

// Builds the firmware configuration: design gains for the drive's slow period and l_y.
core::DriveConfig<Scalar> make_drive_config(const RunOptions& opt, design::DesignResult* design_out);

RunResult run_closed_loop(const Scenario& sc, const RunOptions& opt);

// What the firmware sees of a plant sample: float32, as on the bus.
core::SensorInputs<Scalar> to_firmware(const plant::SensorSample& s);

// The moving-average overshoot of moving_average_overshoot_pct, one sample at a
// time: the running sum over a ring of the last window_s / period_s samples (at most
// as many as were added), the same sums in the same order as over whole columns.
class MovingAverageOvershoot {
 public:
  MovingAverageOvershoot(const StepSpec& st, double window_s, double period_s);
  void add(double t_s, double flowmeter_m3_s);
  double result() const { return worst_; }

 private:
  StepSpec st_;
  std::size_t n_;  // samples averaged
  double dir_, size_;
  std::vector<double> ring_;  // the last min(n_, i) samples
  std::size_t next_ = 0;      // ring_ index of the oldest sample once it is full
  std::size_t i_ = 0;         // samples added
  double sum_ = 0.0;
  double worst_ = 0.0;
};

// Metrics, peak current |i_dq| and ripple-free overshoot of a run, one period at a
// time (what finish_result computes from the rows): the in-process loop adds each
// period without keeping a column of the run.
class RunMetrics {
 public:
  RunMetrics(const Scenario& sc, const plant::PlantParams& pp);
  // One period: the plant's time, flowmeter and d/q currents, the shaped reference
  // and the firmware's voltage telemetry (TraceRow's fields of the same names).
  void add(double t_s, double flow_shaped_m3_s, double flowmeter_m3_s, double id_A, double iq_A, double u_dq_cmd_V,
           double u_limit_V, bool voltage_limited);
  void add(const TraceRow& row) {
    add(row.t_s, row.flow_shaped_m3_s, row.flowmeter_m3_s, row.id_A, row.iq_A, row.u_dq_cmd_V, row.u_limit_V,
        row.voltage_limited);
  }
  // metrics, ripple_free_overshoot_pct and max_abs_current_A of res.
  void finish(RunResult& res) const;

 private:
  MetricsAccumulator acc_;
  std::optional<MovingAverageOvershoot> ripple_;
  double max_abs_current_A_ = 0.0;
  double current_sq_gate_ = -1.0;  // below it a period's |i_dq| cannot raise the peak
};

// Largest excursion beyond the step target of the flowmeter output averaged
// over window_s, in % of the step; rows sampled every period_s.
std::optional<double> moving_average_overshoot_pct(const std::vector<TraceRow>& rows, const StepSpec& st,
                                                   double window_s, double period_s);
// The same on the two columns it needs.
std::optional<double> moving_average_overshoot_pct(const std::vector<double>& t_s,
                                                   const std::vector<double>& flowmeter_m3_s, const StepSpec& st,
                                                   double window_s, double period_s);

// The --json object of fuelpump-sim (and of tools/hil's metrics.json).
std::string run_json(const RunResult& r, const std::string& case_id, const std::string& scenario_name,
                     const std::string& controller);

// CSV with the columns tools/plot_case.py reads (header + one row per period).
void write_trace_csv(std::ostream& os, const RunResult& r, const std::string& controller);
void write_trace_header(std::ostream& os);
void write_trace_row(std::ostream& os, const TraceRow& w, const std::string& controller);

}  // namespace fuelpump::sim
