#include "metrics.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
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

// Indices [first, last) of the samples with lo <= t <= hi (with a tolerance).
std::pair<std::size_t, std::size_t> range_of(const std::vector<double>& t, double lo, double hi,
                                             double tol) {
  const auto first = std::lower_bound(t.begin(), t.end(), lo - tol);
  const auto last = std::upper_bound(first, t.end(), hi + tol);
  return {static_cast<std::size_t>(first - t.begin()), static_cast<std::size_t>(last - t.begin())};
}

std::optional<double> max_abs(const std::vector<double>& v) {
  if (v.empty()) return std::nullopt;
  double m = 0.0;
  for (double x : v) {
    if (!std::isfinite(x)) return std::nullopt;
    m = std::max(m, std::fabs(x));
  }
  return m;
}

std::optional<double> min_of(const std::vector<double>& v) {
  if (v.empty()) return std::nullopt;
  double m = std::numeric_limits<double>::infinity();
  for (double x : v) {
    if (!std::isfinite(x)) return std::nullopt;
    m = std::min(m, x);
  }
  return m;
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
  const std::vector<double>& t = tr.t_s;
  const std::vector<double>& y = tr.flowmeter_m3_s;
  const std::size_t n = t.size();
  const double dt = (t.back() - t.front()) / static_cast<double>(n - 1);
  const double tol = 1e-6 * dt;
  Metrics m;

  if (spec.step) {
    const StepSpec& s = *spec.step;
    const double size = s.to_m3_s - s.from_m3_s;
    const auto [first, last] = range_of(t, s.at_s, s.until_s, tol);
    bool finite = true;
    for (std::size_t i = first; i < last; ++i) finite = finite && std::isfinite(y[i]);
    if (size != 0.0 && first < last && finite) {
      const double dir = size > 0.0 ? 1.0 : -1.0;
      const double threshold = s.from_m3_s + 0.9 * size;
      for (std::size_t i = first; i < last; ++i) {
        if (dir * (y[i] - threshold) < 0.0) continue;
        double t_cross = t[i];
        if (i > first) {
          const double dy = y[i] - y[i - 1];  // nonzero: y[i-1] is below, y[i] at or above
          t_cross = t[i - 1] + (threshold - y[i - 1]) / dy * (t[i] - t[i - 1]);
        }
        m.rise_time_s = std::max(0.0, t_cross - s.at_s);
        break;
      }
      double beyond = 0.0;
      for (std::size_t i = first; i < last; ++i) beyond = std::max(beyond, dir * (y[i] - s.to_m3_s));
      m.overshoot_pct = 100.0 * beyond / std::fabs(size);
    }
  }

  if (spec.window) {
    const auto [first, last] = range_of(t, spec.window->from_s, spec.window->to_s, tol);
    double max_e = 0.0;
    double sum_e = 0.0;
    std::size_t count = 0;
    bool finite = true;
    for (std::size_t i = first; i < last; ++i) {
      const double ref = tr.flow_shaped_m3_s[i];
      if (!std::isfinite(ref) || !std::isfinite(y[i])) {
        finite = false;
        break;
      }
      if (!(ref > 0.0)) continue;
      const double e = std::fabs(y[i] - ref) / ref;
      max_e = std::max(max_e, e);
      sum_e += e;
      ++count;
    }
    if (finite && count > 0) {
      m.max_abs_rel_err_pct = 100.0 * max_e;
      m.mean_abs_rel_err_pct = 100.0 * sum_e / static_cast<double>(count);
    }
  }

  m.peak_iq_a = max_abs(tr.iq_A);
  m.peak_voltage_v = max_abs(tr.u_dq_cmd_V);
  m.voltage_limit_v = min_of(tr.u_limit_V);
  if (!tr.voltage_limited.empty()) {
    const auto flagged = std::count(tr.voltage_limited.begin(), tr.voltage_limited.end(), true);
    m.voltage_limited_fraction = static_cast<double>(flagged) / static_cast<double>(n);
  }
  return m;
}

// ---------------------------------------------------------------- formatting

std::string format_number(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0.0 ? "inf" : "-inf";
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 9);
  if (res.ec != std::errc()) throw std::runtime_error("format_number: to_chars failed");
  return std::string(buf, res.ptr);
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
