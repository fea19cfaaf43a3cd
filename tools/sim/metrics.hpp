#pragma once
// Figures of merit of one simulated run (paper Table 3 and what a real drive
// adds: current and voltage use), their JSON form, and a CSV writer for traces.
//
// Undefined results (no step given, the output never reaches 90 %, no valid
// sample in the window, a series not recorded) are std::nullopt, written as
// JSON null; never a magic number.
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "fuelpump/rig/scenario.hpp"

namespace fuelpump::sim {

// The scenario model is the rig's (plant_emulator/rig); the simulator speaks it.
using namespace fuelpump::rig;  // NOLINT(google-build-using-namespace)

// Uniformly sampled signals of one run, all the same length as t_s.
// t_s, flow_shaped_m3_s and flowmeter_m3_s are required. The other series may
// be left empty when not recorded; their metrics are then null.
struct Trace {
  std::vector<double> t_s;               // uniform, strictly increasing
  std::vector<double> flow_shaped_m3_s;  // command after 1/(T s + 1)
  std::vector<double> flowmeter_m3_s;    // flowmeter output
  std::vector<double> iq_A;
  std::vector<double> u_dq_cmd_V;        // commanded |u_dq| (before limiting)
  std::vector<double> u_limit_V;         // available |u_dq| at that sample
  std::vector<bool> voltage_limited;     // the limiter acted at that sample
};

struct Metrics {
  // Step time to the first time the flowmeter output reaches
  // from + 0.9 (to - from), searched in [at_s, until_s]; linear interpolation
  // between the two samples around the crossing. Sign-aware.
  std::optional<double> rise_time_s;
  // Largest excursion beyond the step target in [at_s, until_s], in % of
  // |to - from|; beyond means above for an up step, below for a down step; 0 if none.
  std::optional<double> overshoot_pct;
  // |flowmeter - shaped| / shaped in %, over the window (both ends included;
  // samples with shaped <= 0 are skipped).
  std::optional<double> max_abs_rel_err_pct;
  std::optional<double> mean_abs_rel_err_pct;
  std::optional<double> peak_iq_a;               // max |iq| over the run
  std::optional<double> peak_voltage_v;          // max commanded |u_dq| over the run
  std::optional<double> voltage_limit_v;         // min of the limit over the run
  std::optional<double> voltage_limited_fraction;  // flagged samples / all samples
};

// Throws std::invalid_argument if the required series are missing, the lengths
// differ, fewer than 2 samples, or t_s is not uniform and strictly increasing.
// The samples go through a MetricsAccumulator whose period is the mean step of t_s.
Metrics compute_metrics(const Trace& trace, const MetricsSpec& spec);

// One index of a Trace: the values of every series at one sample.
struct MetricsSample {
  double t_s;
  double flow_shaped_m3_s;
  double flowmeter_m3_s;
  double iq_A;
  double u_dq_cmd_V;
  double u_limit_V;
  bool voltage_limited;
};

// Which optional series of a Trace the samples carry; the metrics of the others are
// null (as for an empty Trace column), whatever the samples hold in those fields.
struct MetricsSeries {
  bool iq_A = true;
  bool u_dq_cmd_V = true;
  bool u_limit_V = true;
  bool voltage_limited = true;
};

// The metrics of compute_metrics, one sample at a time: running sums and extremes, no
// stored series, so a run costs the same memory at any length. Fed the samples of a
// Trace with period_s = its mean step it gives compute_metrics' result bit for bit
// (compute_metrics is this class on the columns). The windows of the spec take samples
// within 1e-6 period_s of their ends.
class MetricsAccumulator {
 public:
  // Throws std::invalid_argument unless period_s is positive and finite.
  MetricsAccumulator(const MetricsSpec& spec, double period_s, MetricsSeries series = {});
  // Throws std::invalid_argument if s.t_s is not the previous sample's time plus
  // period_s (within 1e-6 period_s): t_s must be uniform and strictly increasing.
  void add(const MetricsSample& s);
  std::size_t samples() const { return n_; }
  // Throws std::invalid_argument with fewer than 2 samples.
  Metrics result() const;

 private:
  // Running state of the step metrics over [at_s, until_s].
  struct StepState {
    bool any = false;         // a sample in the range
    bool finite = true;       // every flowmeter sample in the range finite
    bool risen = false;       // the 90 % crossing found
    double rise_time_s = 0.0;
    double beyond = 0.0;      // largest dir * (y - to)
    double t_prev = 0.0, y_prev = 0.0;  // the previous sample in the range
  };
  // Running state of the tracking errors over the window.
  struct WindowState {
    bool finite = true;  // false from the first non-finite sample on (the rest is not looked at)
    double max_e = 0.0, sum_e = 0.0;
    std::size_t count = 0;
  };
  // Largest |x| of a series, null from its first non-finite sample on.
  struct PeakAbs {
    bool finite = true;
    double m = 0.0;
    void add(double x);
  };

  MetricsSpec spec_;
  double dt_, tol_;
  MetricsSeries series_;
  std::size_t n_ = 0;
  double t_last_ = 0.0;
  StepState step_;
  WindowState window_;
  PeakAbs iq_, u_cmd_;
  bool limit_finite_ = true;
  double limit_min_;
  std::size_t limited_ = 0;
};

// A JSON value for the extra keys of metrics_json.
class JsonValue {
 public:
  JsonValue() = default;                              // null
  JsonValue(std::nullptr_t) {}                        // null
  JsonValue(bool b) : text_(b ? "true" : "false") {}
  JsonValue(int v) : text_(std::to_string(v)) {}
  JsonValue(long v) : text_(std::to_string(v)) {}
  JsonValue(long long v) : text_(std::to_string(v)) {}
  JsonValue(unsigned v) : text_(std::to_string(v)) {}
  JsonValue(unsigned long v) : text_(std::to_string(v)) {}
  JsonValue(unsigned long long v) : text_(std::to_string(v)) {}
  JsonValue(double v);                                // non-finite -> null
  JsonValue(std::optional<double> v);                 // nullopt -> null
  JsonValue(const char* s);
  JsonValue(const std::string& s);
  const std::string& text() const { return text_; }  // the JSON text of the value

 private:
  std::string text_ = "null";
};
using JsonExtras = std::vector<std::pair<std::string, JsonValue>>;

// One JSON object on one line, keys in this order:
//   case, controller, preview_ms, rise_time_s, overshoot_pct, max_abs_rel_err_pct,
//   mean_abs_rel_err_pct, peak_iq_a, peak_voltage_v, voltage_limit_v,
//   voltage_limited_fraction, then the extras in their order.
// Numbers as %.9g (locale independent), non-finite preview_ms as null.
// Throws std::invalid_argument if an extra key repeats a key.
std::string metrics_json(const Metrics& m, const std::string& case_id,
                         const std::string& controller, double preview_ms,
                         const JsonExtras& extras = {});

// %.9g of v, locale independent; "nan", "inf", "-inf" for non-finite values.
std::string format_number(double v);
// The same text written at first, which must have room for kNumberChars characters
// (%.9g of a double is at most 16); returns the end of the text (no terminating zero).
inline constexpr std::size_t kNumberChars = 24;
char* write_number(char* first, double v);
// s as a JSON string literal, quotes included.
std::string json_quote(const std::string& s);

// Trace columns tools/plot_case.py needs (it accepts more).
inline constexpr std::array<const char*, 12> kPlotColumns = {
    "t_s",           // time
    "controller",    // label of the run, e.g. "pasmc", "smc", "pi" (optional for the plot)
    "flow_cmd_lpm",  // raw demanded flow
    "flow_shaped_lpm",  // after 1/(0.01 s + 1)
    "flowmeter_lpm",    // flowmeter output
    "flow_lpm",         // actual pump flow
    "omega_rpm",        // shaft speed
    "id_A", "iq_A",     // d/q currents
    "ud_V", "uq_V",     // applied d/q voltages (after limiting)
    "u_limit_V",        // available |u_dq|
};
// Optional columns the plot also draws when present:
//   u_dq_cmd_V (commanded |u_dq| before limiting), voltage_limited (0/1).

// A cell of a CSV row: a number (%.9g) or a text (quoted when it needs it).
class CsvCell {
 public:
  CsvCell(double v) : text_(format_number(v)) {}
  CsvCell(int v) : text_(std::to_string(v)) {}
  CsvCell(long v) : text_(std::to_string(v)) {}
  CsvCell(long long v) : text_(std::to_string(v)) {}
  CsvCell(unsigned v) : text_(std::to_string(v)) {}
  CsvCell(unsigned long v) : text_(std::to_string(v)) {}
  CsvCell(unsigned long long v) : text_(std::to_string(v)) {}
  CsvCell(bool b) : text_(b ? "1" : "0") {}
  CsvCell(const char* s);
  CsvCell(const std::string& s);
  const std::string& text() const { return text_; }

 private:
  std::string text_;
};

// Writes a header row on construction, then one row per call, '\n' line ends.
class CsvWriter {
 public:
  CsvWriter(std::ostream& out, std::vector<std::string> columns);
  // Throws std::invalid_argument if the row does not have one cell per column.
  void row(const std::vector<CsvCell>& cells);
  const std::vector<std::string>& columns() const { return columns_; }
  std::size_t rows_written() const { return rows_; }

 private:
  std::ostream& out_;
  std::vector<std::string> columns_;
  std::size_t rows_ = 0;
};

}  // namespace fuelpump::sim
