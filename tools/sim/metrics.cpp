#include "metrics.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <set>
#include <stdexcept>
#include <system_error>

namespace fuelpump::sim {

namespace {

void check_trace(const Trace& tr) {
  const std::size_t n = tr.t_s.size();
  if (n < 2) throw std::invalid_argument("compute_metrics: need at least 2 samples of t_s");
  const auto same = [n](std::size_t size, const char* name, bool optional) {
    if (optional && size == 0) return;
    if (size != n)
      throw std::invalid_argument(std::string("compute_metrics: ") + name + " has " +
                                  std::to_string(size) + " samples, t_s has " + std::to_string(n));
  };
  same(tr.flow_shaped_m3_s.size(), "flow_shaped_m3_s", false);
  same(tr.flowmeter_m3_s.size(), "flowmeter_m3_s", false);
  same(tr.iq_A.size(), "iq_A", true);
  same(tr.u_dq_cmd_V.size(), "u_dq_cmd_V", true);
  same(tr.u_limit_V.size(), "u_limit_V", true);
  same(tr.voltage_limited.size(), "voltage_limited", true);

  const double dt = (tr.t_s.back() - tr.t_s.front()) / static_cast<double>(n - 1);
  if (!(dt > 0.0) || !std::isfinite(dt))
    throw std::invalid_argument("compute_metrics: t_s must be strictly increasing");
  const double tol = 1e-6 * dt;
  for (std::size_t i = 1; i < n; ++i) {
    const double d = tr.t_s[i] - tr.t_s[i - 1];
    if (!(std::fabs(d - dt) <= tol))
      throw std::invalid_argument("compute_metrics: t_s is not uniformly sampled at index " +
                                  std::to_string(i) + " (step " + format_number(d) +
                                  " s, mean step " + format_number(dt) + " s)");
  }
}

bool needs_csv_quotes(const std::string& s) {
  if (s.empty()) return false;
  if (s.front() == ' ' || s.back() == ' ') return true;
  return s.find_first_of(",\"\r\n") != std::string::npos;
}

std::string csv_text(const std::string& s) {
  if (!needs_csv_quotes(s)) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
  return out;
}

}  // namespace

Metrics compute_metrics(const Trace& tr, const MetricsSpec& spec) {
  check_trace(tr);
  const std::size_t n = tr.t_s.size();
  const double dt = (tr.t_s.back() - tr.t_s.front()) / static_cast<double>(n - 1);
  const MetricsSeries series{!tr.iq_A.empty(), !tr.u_dq_cmd_V.empty(), !tr.u_limit_V.empty(),
                             !tr.voltage_limited.empty()};
  MetricsAccumulator acc(spec, dt, series);
  for (std::size_t i = 0; i < n; ++i) {
    acc.add({tr.t_s[i], tr.flow_shaped_m3_s[i], tr.flowmeter_m3_s[i], series.iq_A ? tr.iq_A[i] : 0.0,
             series.u_dq_cmd_V ? tr.u_dq_cmd_V[i] : 0.0, series.u_limit_V ? tr.u_limit_V[i] : 0.0,
             series.voltage_limited && tr.voltage_limited[i]});
  }
  return acc.result();
}

// ---------------------------------------------------------------- running metrics

MetricsAccumulator::MetricsAccumulator(const MetricsSpec& spec, double period_s, MetricsSeries series)
    : spec_(spec), dt_(period_s), tol_(1e-6 * period_s), series_(series),
      limit_min_(std::numeric_limits<double>::infinity()) {
  if (!(period_s > 0.0) || !std::isfinite(period_s))
    throw std::invalid_argument("MetricsAccumulator: the sampling period must be positive and finite, not " +
                                format_number(period_s));
}

void MetricsAccumulator::PeakAbs::add(double x) {
  if (!finite) return;
  if (!std::isfinite(x)) {
    finite = false;
    return;
  }
  m = std::max(m, std::fabs(x));
}

void MetricsAccumulator::add(const MetricsSample& s) {
  const double t = s.t_s;
  const double y = s.flowmeter_m3_s;
  if (n_ > 0) {
    const double d = t - t_last_;
    if (!(std::fabs(d - dt_) <= tol_))
      throw std::invalid_argument("compute_metrics: t_s is not uniformly sampled at index " + std::to_string(n_) +
                                  " (step " + format_number(d) + " s, period " + format_number(dt_) + " s)");
  }
  t_last_ = t;
  ++n_;

  if (spec_.step) {
    const StepSpec& st = *spec_.step;
    // both ends included, within the tolerance (t_s is increasing: the range is one run of samples)
    if (t >= st.at_s - tol_ && t <= st.until_s + tol_) {
      const double size = st.to_m3_s - st.from_m3_s;
      const double dir = size > 0.0 ? 1.0 : -1.0;
      step_.finite = step_.finite && std::isfinite(y);
      if (!step_.risen) {
        const double threshold = st.from_m3_s + 0.9 * size;
        if (!(dir * (y - threshold) < 0.0)) {
          double t_cross = t;
          if (step_.any) {
            const double dy = y - step_.y_prev;  // nonzero: y_prev is below, y at or above
            t_cross = step_.t_prev + (threshold - step_.y_prev) / dy * (t - step_.t_prev);
          }
          step_.rise_time_s = std::max(0.0, t_cross - st.at_s);
          step_.risen = true;
        }
      }
      step_.beyond = std::max(step_.beyond, dir * (y - st.to_m3_s));
      step_.any = true;
      step_.t_prev = t;
      step_.y_prev = y;
    }
  }

  if (spec_.window && window_.finite && t >= spec_.window->from_s - tol_ && t <= spec_.window->to_s + tol_) {
    const double ref = s.flow_shaped_m3_s;
    if (!std::isfinite(ref) || !std::isfinite(y)) {
      window_.finite = false;  // null, whatever follows
    } else if (ref > 0.0) {
      const double e = std::fabs(y - ref) / ref;
      window_.max_e = std::max(window_.max_e, e);
      window_.sum_e += e;
      ++window_.count;
    }
  }

  if (series_.iq_A) iq_.add(s.iq_A);
  if (series_.u_dq_cmd_V) u_cmd_.add(s.u_dq_cmd_V);
  if (series_.u_limit_V && limit_finite_) {
    if (std::isfinite(s.u_limit_V)) {
      limit_min_ = std::min(limit_min_, s.u_limit_V);
    } else {
      limit_finite_ = false;
    }
  }
  if (series_.voltage_limited && s.voltage_limited) ++limited_;
}

Metrics MetricsAccumulator::result() const {
  if (n_ < 2) throw std::invalid_argument("compute_metrics: need at least 2 samples of t_s");
  Metrics m;
  if (spec_.step) {
    const StepSpec& st = *spec_.step;
    const double size = st.to_m3_s - st.from_m3_s;
    if (size != 0.0 && step_.any && step_.finite) {
      if (step_.risen) m.rise_time_s = step_.rise_time_s;
      m.overshoot_pct = 100.0 * step_.beyond / std::fabs(size);
    }
  }
  if (spec_.window && window_.finite && window_.count > 0) {
    m.max_abs_rel_err_pct = 100.0 * window_.max_e;
    m.mean_abs_rel_err_pct = 100.0 * window_.sum_e / static_cast<double>(window_.count);
  }
  if (series_.iq_A && iq_.finite) m.peak_iq_a = iq_.m;
  if (series_.u_dq_cmd_V && u_cmd_.finite) m.peak_voltage_v = u_cmd_.m;
  if (series_.u_limit_V && limit_finite_) m.voltage_limit_v = limit_min_;
  if (series_.voltage_limited)
    m.voltage_limited_fraction = static_cast<double>(limited_) / static_cast<double>(n_);
  return m;
}

// ---------------------------------------------------------------- formatting

char* write_number(char* first, double v) {
  const auto copy = [first](const char* text, std::size_t n) {
    std::memcpy(first, text, n);
    return first + n;
  };
  if (std::isnan(v)) return copy("nan", 3);
  if (std::isinf(v)) return v > 0.0 ? copy("inf", 3) : copy("-inf", 4);
  const auto res = std::to_chars(first, first + kNumberChars, v, std::chars_format::general, 9);
  if (res.ec != std::errc()) throw std::runtime_error("format_number: to_chars failed");
  return res.ptr;
}

std::string format_number(double v) {
  char buf[kNumberChars];
  return std::string(buf, write_number(buf, v));
}

std::string json_quote(const std::string& s) {
  std::string out = "\"";
  for (char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\b': out += "\\b"; break;
      case '\f': out += "\\f"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default:
        if (c < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(c));
          out += buf;
        } else {
          out += ch;
        }
    }
  }
  out += '"';
  return out;
}

JsonValue::JsonValue(double v) : text_(std::isfinite(v) ? format_number(v) : "null") {}
JsonValue::JsonValue(std::optional<double> v)
    : text_(v && std::isfinite(*v) ? format_number(*v) : "null") {}
JsonValue::JsonValue(const char* s) : text_(s == nullptr ? "null" : json_quote(s)) {}
JsonValue::JsonValue(const std::string& s) : text_(json_quote(s)) {}

std::string metrics_json(const Metrics& m, const std::string& case_id,
                         const std::string& controller, double preview_ms,
                         const JsonExtras& extras) {
  const std::pair<const char*, JsonValue> fixed[] = {
      {"case", JsonValue(case_id)},
      {"controller", JsonValue(controller)},
      {"preview_ms", JsonValue(preview_ms)},
      {"rise_time_s", JsonValue(m.rise_time_s)},
      {"overshoot_pct", JsonValue(m.overshoot_pct)},
      {"max_abs_rel_err_pct", JsonValue(m.max_abs_rel_err_pct)},
      {"mean_abs_rel_err_pct", JsonValue(m.mean_abs_rel_err_pct)},
      {"peak_iq_a", JsonValue(m.peak_iq_a)},
      {"peak_voltage_v", JsonValue(m.peak_voltage_v)},
      {"voltage_limit_v", JsonValue(m.voltage_limit_v)},
      {"voltage_limited_fraction", JsonValue(m.voltage_limited_fraction)},
  };
  std::set<std::string> seen;
  std::string out = "{";
  for (const auto& [key, value] : fixed) {
    if (seen.size() > 0) out += ", ";
    seen.insert(key);
    out += json_quote(key) + ": " + value.text();
  }
  for (const auto& [key, value] : extras) {
    if (!seen.insert(key).second)
      throw std::invalid_argument("metrics_json: key '" + key + "' given twice");
    out += ", " + json_quote(key) + ": " + value.text();
  }
  out += "}";
  return out;
}

// ---------------------------------------------------------------- csv

CsvCell::CsvCell(const char* s) : text_(csv_text(s == nullptr ? std::string() : std::string(s))) {}
CsvCell::CsvCell(const std::string& s) : text_(csv_text(s)) {}

CsvWriter::CsvWriter(std::ostream& out, std::vector<std::string> columns)
    : out_(out), columns_(std::move(columns)) {
  if (columns_.empty()) throw std::invalid_argument("CsvWriter: no columns");
  for (std::size_t i = 0; i < columns_.size(); ++i) {
    if (i > 0) out_ << ',';
    out_ << csv_text(columns_[i]);
  }
  out_ << '\n';
}

void CsvWriter::row(const std::vector<CsvCell>& cells) {
  if (cells.size() != columns_.size())
    throw std::invalid_argument("CsvWriter: row has " + std::to_string(cells.size()) +
                                " cells, header has " + std::to_string(columns_.size()));
  std::string line;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (i > 0) line += ',';
    line += cells[i].text();
  }
  line += '\n';
  out_ << line;
  ++rows_;
}

}  // namespace fuelpump::sim
