#include "metrics.hpp"

#include <gtest/gtest.h>

#include <cctype>
#include <charconv>
#include <clocale>
#include <cmath>
#include <limits>
#include <locale>
#include <map>
#include <sstream>
#include <string>
#include <variant>
#include <vector>

using fuelpump::sim::compute_metrics;
using fuelpump::sim::CsvWriter;
using fuelpump::sim::format_number;
using fuelpump::sim::JsonExtras;
using fuelpump::sim::lpm_to_m3_s;
using fuelpump::sim::Metrics;
using fuelpump::sim::metrics_json;
using fuelpump::sim::MetricsSpec;
using fuelpump::sim::StepSpec;
using fuelpump::sim::Trace;
using fuelpump::sim::WindowSpec;

namespace {

const double kPi = std::acos(-1.0);
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// t = k dt for k = 0..round(duration/dt).
std::vector<double> times(double duration_s, double dt) {
  const auto n = static_cast<std::size_t>(std::llround(duration_s / dt)) + 1;
  std::vector<double> t(n);
  for (std::size_t k = 0; k < n; ++k) t[k] = static_cast<double>(k) * dt;
  return t;
}

template <typename F>
Trace trace_of(const std::vector<double>& t, F flowmeter, double shaped_m3_s) {
  Trace tr;
  tr.t_s = t;
  for (double x : t) {
    tr.flowmeter_m3_s.push_back(flowmeter(x));
    tr.flow_shaped_m3_s.push_back(shaped_m3_s);
  }
  return tr;
}

MetricsSpec step_spec(double at, double from, double to, double until) {
  MetricsSpec s;
  s.step = StepSpec{at, from, to, until};
  return s;
}

// Unit step response of w^2 / (s^2 + 2 z w s + w^2).
double second_order(double t, double zeta, double wn) {
  if (t <= 0.0) return 0.0;
  const double wd = wn * std::sqrt(1.0 - zeta * zeta);
  return 1.0 - std::exp(-zeta * wn * t) / std::sqrt(1.0 - zeta * zeta) *
                   std::sin(wd * t + std::acos(zeta));
}

// ------------------------------------------------------------ a tiny JSON reader
// Flat objects only: {"key": string | number | true | false | null, ...}.
using JsonScalar = std::variant<std::nullptr_t, bool, double, std::string>;
struct JsonObject {
  std::vector<std::string> keys;  // in order
  std::map<std::string, JsonScalar> values;
};

class JsonReader {
 public:
  explicit JsonReader(std::string s) : s_(std::move(s)) {}
  bool parse(JsonObject& out) {
    ws();
    if (!eat('{')) return false;
    ws();
    if (eat('}')) return end();
    while (true) {
      ws();
      std::string key;
      if (!string(key)) return false;
      ws();
      if (!eat(':')) return false;
      ws();
      JsonScalar v;
      if (!value(v)) return false;
      if (out.values.count(key) != 0) return false;
      out.keys.push_back(key);
      out.values[key] = v;
      ws();
      if (eat(',')) continue;
      if (eat('}')) return end();
      return false;
    }
  }

 private:
  bool end() {
    ws();
    return i_ == s_.size();
  }
  void ws() {
    while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\n' || s_[i_] == '\t' || s_[i_] == '\r')) ++i_;
  }
  bool eat(char c) {
    if (i_ < s_.size() && s_[i_] == c) {
      ++i_;
      return true;
    }
    return false;
  }
  bool literal(const char* word) {
    const std::string w(word);
    if (s_.compare(i_, w.size(), w) != 0) return false;
    i_ += w.size();
    return true;
  }
  bool string(std::string& out) {
    if (!eat('"')) return false;
    while (i_ < s_.size()) {
      const char c = s_[i_++];
      if (c == '"') return true;
      if (static_cast<unsigned char>(c) < 0x20) return false;
      if (c != '\\') {
        out += c;
        continue;
      }
      if (i_ >= s_.size()) return false;
      const char e = s_[i_++];
      switch (e) {
        case '"': out += '"'; break;
        case '\\': out += '\\'; break;
        case '/': out += '/'; break;
        case 'b': out += '\b'; break;
        case 'f': out += '\f'; break;
        case 'n': out += '\n'; break;
        case 'r': out += '\r'; break;
        case 't': out += '\t'; break;
        case 'u': {
          if (i_ + 4 > s_.size()) return false;
          unsigned code = 0;
          const auto r = std::from_chars(s_.data() + i_, s_.data() + i_ + 4, code, 16);
          if (r.ptr != s_.data() + i_ + 4 || code > 0x7f) return false;  // ASCII escapes only
          out += static_cast<char>(code);
          i_ += 4;
          break;
        }
        default: return false;
      }
    }
    return false;
  }
  bool value(JsonScalar& v) {
    if (i_ >= s_.size()) return false;
    if (s_[i_] == '"') {
      std::string str;
      if (!string(str)) return false;
      v = str;
      return true;
    }
    if (literal("null")) { v = nullptr; return true; }
    if (literal("true")) { v = true; return true; }
    if (literal("false")) { v = false; return true; }
    // JSON number grammar (strict: no leading '+', no leading zeros, no "nan").
    const std::size_t start = i_;
    eat('-');
    if (eat('0')) {
    } else if (i_ < s_.size() && s_[i_] >= '1' && s_[i_] <= '9') {
      while (i_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[i_]))) ++i_;
    } else {
      return false;
    }
    if (eat('.')) {
      if (!(i_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[i_])))) return false;
      while (i_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[i_]))) ++i_;
    }
    if (eat('e') || eat('E')) {
      if (!eat('+')) eat('-');
      if (!(i_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[i_])))) return false;
      while (i_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[i_]))) ++i_;
    }
    double d = 0.0;
    const auto r = std::from_chars(s_.data() + start, s_.data() + i_, d);
    if (r.ec != std::errc() || r.ptr != s_.data() + i_) return false;
    v = d;
    return true;
  }
  std::string s_;
  std::size_t i_ = 0;
};

JsonObject parse_json(const std::string& s) {
  JsonObject o;
  EXPECT_TRUE(JsonReader(s).parse(o)) << "not a flat JSON object: " << s;
  return o;
}

double number(const JsonObject& o, const std::string& key) {
  const auto it = o.values.find(key);
  if (it == o.values.end() || !std::holds_alternative<double>(it->second)) {
    ADD_FAILURE() << key << " is not a number";
    return kNaN;
  }
  return std::get<double>(it->second);
}

bool is_null(const JsonObject& o, const std::string& key) {
  const auto it = o.values.find(key);
  return it != o.values.end() && std::holds_alternative<std::nullptr_t>(it->second);
}

const std::vector<std::string> kKeys = {
    "case", "controller", "preview_ms", "rise_time_s", "overshoot_pct", "max_abs_rel_err_pct",
    "mean_abs_rel_err_pct", "peak_iq_a", "peak_voltage_v", "voltage_limit_v",
    "voltage_limited_fraction"};

}  // namespace

// ------------------------------------------------------------ rise time and overshoot

TEST(MetricsStep, FirstOrderRiseTimeIsTauLn10) {
  const double from = lpm_to_m3_s(10.0), to = lpm_to_m3_s(35.0), at = 0.05, tau = 0.005;
  const auto t = times(0.4, 1e-5);
  const Trace tr = trace_of(
      t, [&](double x) { return x < at ? from : to + (from - to) * std::exp(-(x - at) / tau); }, to);
  const Metrics m = compute_metrics(tr, step_spec(at, from, to, 0.4));
  ASSERT_TRUE(m.rise_time_s.has_value());
  EXPECT_NEAR(*m.rise_time_s, tau * std::log(10.0), 1e-8);
  ASSERT_TRUE(m.overshoot_pct.has_value());
  EXPECT_EQ(*m.overshoot_pct, 0.0);
}

TEST(MetricsStep, RiseTimeInterpolatesBetweenSamples) {
  const double from = 1.0, to = 2.0, at = 0.05, tau = 0.005;
  const auto t = times(0.2, 1e-3);  // coarse: 1 ms samples, 11.5 ms rise
  const Trace tr = trace_of(
      t, [&](double x) { return x < at ? from : to + (from - to) * std::exp(-(x - at) / tau); }, to);
  const Metrics m = compute_metrics(tr, step_spec(at, from, to, 0.2));
  ASSERT_TRUE(m.rise_time_s.has_value());
  EXPECT_NEAR(*m.rise_time_s, tau * std::log(10.0), 5e-5);  // far better than a sample
  EXPECT_GT(std::fabs(*m.rise_time_s - 0.012), 1e-4);        // not just the next sample time
}

TEST(MetricsStep, SecondOrderOvershoot) {
  const double zeta = 0.5, wn = 2.0 * kPi * 30.0, at = 0.05;
  const double from = lpm_to_m3_s(20.0), to = lpm_to_m3_s(56.0);
  const auto t = times(0.4, 1e-5);
  const Trace tr = trace_of(
      t, [&](double x) { return from + (to - from) * second_order(x - at, zeta, wn); }, to);
  const Metrics m = compute_metrics(tr, step_spec(at, from, to, 0.4));
  const double expected = 100.0 * std::exp(-zeta * kPi / std::sqrt(1.0 - zeta * zeta));  // 16.30 %
  ASSERT_TRUE(m.overshoot_pct.has_value());
  EXPECT_NEAR(*m.overshoot_pct, expected, 1e-4);
  // 90 % time of the analytic response, by bisection before the first peak.
  double lo = 0.0, hi = kPi / (wn * std::sqrt(1.0 - zeta * zeta));
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (second_order(mid, zeta, wn) < 0.9 ? lo : hi) = mid;
  }
  ASSERT_TRUE(m.rise_time_s.has_value());
  EXPECT_NEAR(*m.rise_time_s, lo, 1e-8);
}

TEST(MetricsStep, DownStepIsSignAware) {
  const double zeta = 0.5, wn = 2.0 * kPi * 30.0, at = 0.05, tau = 0.004;
  const double from = lpm_to_m3_s(56.0), to = lpm_to_m3_s(20.0);
  const auto t = times(0.4, 1e-5);
  // First order from above: reaches 90 % of the way down, never below the target.
  const Trace a = trace_of(
      t, [&](double x) { return x < at ? from : to + (from - to) * std::exp(-(x - at) / tau); }, to);
  const Metrics ma = compute_metrics(a, step_spec(at, from, to, 0.4));
  ASSERT_TRUE(ma.rise_time_s && ma.overshoot_pct);
  EXPECT_NEAR(*ma.rise_time_s, tau * std::log(10.0), 1e-8);
  EXPECT_EQ(*ma.overshoot_pct, 0.0);
  // Underdamped: the excursion below the target counts.
  const Trace b = trace_of(
      t, [&](double x) { return from + (to - from) * second_order(x - at, zeta, wn); }, to);
  const Metrics mb = compute_metrics(b, step_spec(at, from, to, 0.4));
  ASSERT_TRUE(mb.overshoot_pct.has_value());
  EXPECT_NEAR(*mb.overshoot_pct, 100.0 * std::exp(-zeta * kPi / std::sqrt(1.0 - zeta * zeta)), 1e-4);
}

TEST(MetricsStep, NeverReaching90PercentIsNull) {
  const double from = 1.0, to = 2.0, at = 0.05, tau = 0.005;
  const auto t = times(0.4, 1e-5);
  // Settles at 85 % of the step.
  const Trace tr = trace_of(
      t, [&](double x) { return x < at ? from : from + 0.85 * (1.0 - std::exp(-(x - at) / tau)); }, to);
  const Metrics m = compute_metrics(tr, step_spec(at, from, to, 0.4));
  EXPECT_FALSE(m.rise_time_s.has_value());
  ASSERT_TRUE(m.overshoot_pct.has_value());
  EXPECT_EQ(*m.overshoot_pct, 0.0);
  const JsonObject o = parse_json(metrics_json(m, "1", "pi", 0.0));
  EXPECT_TRUE(is_null(o, "rise_time_s"));
  EXPECT_EQ(number(o, "overshoot_pct"), 0.0);
}

TEST(MetricsStep, OnlyLooksUpToUntil) {
  const double from = 1.0, to = 2.0, at = 0.05;
  const auto t = times(0.4, 1e-4);
  // Reaches the target at 0.06 s and stays; a later command change takes it to 3 at 0.2 s.
  const Trace tr = trace_of(t, [&](double x) { return x < at ? from : (x < 0.06 ? from + (x - at) * 100.0 : (x < 0.2 ? to : 3.0)); }, to);
  const Metrics m = compute_metrics(tr, step_spec(at, from, to, 0.2 - 1e-3));
  ASSERT_TRUE(m.rise_time_s && m.overshoot_pct);
  EXPECT_NEAR(*m.rise_time_s, 0.009, 1e-9);
  EXPECT_NEAR(*m.overshoot_pct, 0.0, 1e-9);
  const Metrics all = compute_metrics(tr, step_spec(at, from, to, 0.4));
  EXPECT_NEAR(*all.overshoot_pct, 100.0, 1e-9);
}

TEST(MetricsStep, NoStepSpecGivesNulls) {
  const auto t = times(0.1, 1e-4);
  const Metrics m = compute_metrics(trace_of(t, [](double) { return 1.0; }, 1.0), MetricsSpec{});
  EXPECT_FALSE(m.rise_time_s.has_value());
  EXPECT_FALSE(m.overshoot_pct.has_value());
  EXPECT_FALSE(m.max_abs_rel_err_pct.has_value());
  EXPECT_FALSE(m.mean_abs_rel_err_pct.has_value());
  EXPECT_FALSE(m.peak_iq_a.has_value());
  EXPECT_FALSE(m.voltage_limited_fraction.has_value());
}

// ------------------------------------------------------------ tracking errors

TEST(MetricsWindow, SinusoidalRippleMaxAndMean) {
  const double shaped = lpm_to_m3_s(35.0), a = 0.02, f = 100.0;
  const auto t = times(0.4, 1e-5);
  const Trace tr = trace_of(
      t, [&](double x) { return shaped * (1.0 + a * std::sin(2.0 * kPi * f * x)); }, shaped);
  MetricsSpec spec;
  spec.window = WindowSpec{0.25, 0.4};  // 15 whole periods
  const Metrics m = compute_metrics(tr, spec);
  ASSERT_TRUE(m.max_abs_rel_err_pct && m.mean_abs_rel_err_pct);
  EXPECT_NEAR(*m.max_abs_rel_err_pct, 100.0 * a, 1e-9);
  EXPECT_NEAR(*m.mean_abs_rel_err_pct, 100.0 * a * 2.0 / kPi, 1e-3 * 100.0 * a * 2.0 / kPi);
}

TEST(MetricsWindow, RelativeToShapedCommandInWindowOnly) {
  const auto t = times(0.4, 1e-4);
  Trace tr;
  tr.t_s = t;
  for (double x : t) {
    const double ref = 1.0 + x;                       // a moving reference
    tr.flow_shaped_m3_s.push_back(ref);
    tr.flowmeter_m3_s.push_back(x < 0.25 ? 0.0 : ref * 1.01);  // 1 % high in the window, off before
  }
  MetricsSpec spec;
  spec.window = WindowSpec{0.25, 0.4};
  const Metrics m = compute_metrics(tr, spec);
  ASSERT_TRUE(m.max_abs_rel_err_pct && m.mean_abs_rel_err_pct);
  EXPECT_NEAR(*m.max_abs_rel_err_pct, 1.0, 1e-9);
  EXPECT_NEAR(*m.mean_abs_rel_err_pct, 1.0, 1e-9);
}

TEST(MetricsWindow, ZeroReferenceAndNonFiniteAreNull) {
  const auto t = times(0.4, 1e-4);
  MetricsSpec spec;
  spec.window = WindowSpec{0.25, 0.4};
  const Metrics zero = compute_metrics(trace_of(t, [](double) { return 0.1; }, 0.0), spec);
  EXPECT_FALSE(zero.max_abs_rel_err_pct.has_value());
  EXPECT_FALSE(zero.mean_abs_rel_err_pct.has_value());
  const Metrics nan = compute_metrics(
      trace_of(t, [](double x) { return x > 0.3 ? kNaN : 1.0; }, 1.0), spec);
  EXPECT_FALSE(nan.max_abs_rel_err_pct.has_value());
  const std::string json = metrics_json(nan, "3", "smc", 2.0);
  EXPECT_NE(json.find("\"max_abs_rel_err_pct\": null"), std::string::npos) << json;
}

// ------------------------------------------------------------ current and voltage

TEST(MetricsDrive, PeaksLimitAndLimitedFraction) {
  const auto t = times(0.1, 1e-3);  // 101 samples
  Trace tr = trace_of(t, [](double) { return 1.0; }, 1.0);
  for (std::size_t k = 0; k < t.size(); ++k) {
    tr.iq_A.push_back(k == 40 ? -40.0 : (k == 60 ? 30.0 : 5.0));
    tr.u_dq_cmd_V.push_back(k == 70 ? 190.0 : 100.0);
    tr.u_limit_V.push_back(k == 10 ? 150.0 : 155.9);
    tr.voltage_limited.push_back(k % 4 == 0);  // 26 of 101
  }
  const Metrics m = compute_metrics(tr, MetricsSpec{});
  ASSERT_TRUE(m.peak_iq_a && m.peak_voltage_v && m.voltage_limit_v && m.voltage_limited_fraction);
  EXPECT_EQ(*m.peak_iq_a, 40.0);
  EXPECT_EQ(*m.peak_voltage_v, 190.0);
  EXPECT_EQ(*m.voltage_limit_v, 150.0);
  EXPECT_DOUBLE_EQ(*m.voltage_limited_fraction, 26.0 / 101.0);
}

TEST(MetricsInput, RejectsBadTraces) {
  const auto t = times(0.1, 1e-3);
  const Trace good = trace_of(t, [](double) { return 1.0; }, 1.0);
  EXPECT_NO_THROW(compute_metrics(good, MetricsSpec{}));

  Trace shorter = good;
  shorter.flowmeter_m3_s.pop_back();
  EXPECT_THROW(compute_metrics(shorter, MetricsSpec{}), std::invalid_argument);

  Trace bad_optional = good;
  bad_optional.iq_A = {1.0, 2.0};
  EXPECT_THROW(compute_metrics(bad_optional, MetricsSpec{}), std::invalid_argument);

  Trace uneven = good;
  uneven.t_s[50] += 3e-4;
  EXPECT_THROW(compute_metrics(uneven, MetricsSpec{}), std::invalid_argument);

  Trace one;
  one.t_s = {0.0};
  one.flowmeter_m3_s = {1.0};
  one.flow_shaped_m3_s = {1.0};
  EXPECT_THROW(compute_metrics(one, MetricsSpec{}), std::invalid_argument);

  Trace backwards = good;
  for (double& x : backwards.t_s) x = -x;
  EXPECT_THROW(compute_metrics(backwards, MetricsSpec{}), std::invalid_argument);
}

// ------------------------------------------------------------ JSON

TEST(MetricsJson, KeysInOrderAndValuesRoundTrip) {
  Metrics m;
  m.rise_time_s = 0.0201234567891;
  m.overshoot_pct = 0.0;
  m.max_abs_rel_err_pct = 0.567;
  m.mean_abs_rel_err_pct = 0.439;
  m.peak_iq_a = 61.25;
  m.peak_voltage_v = 160.123456789;
  m.voltage_limit_v = 155.884573;
  m.voltage_limited_fraction = 1.0 / 3.0;
  const JsonExtras extras = {{"scenario", "case1"},
                             {"note", "say \"hi\"\\\n\tok\x01"},
                             {"samples", 4001},
                             {"dt_s", 1e-4},
                             {"anti_windup", true},
                             {"settling_s", std::optional<double>{}}};
  const std::string json = metrics_json(m, "2.1", "pasmc", 2.0, extras);
  EXPECT_EQ(json.find('\n'), std::string::npos) << "one line";
  const JsonObject o = parse_json(json);
  ASSERT_GE(o.keys.size(), kKeys.size());
  for (std::size_t i = 0; i < kKeys.size(); ++i) EXPECT_EQ(o.keys[i], kKeys[i]);
  EXPECT_EQ(o.keys.size(), kKeys.size() + extras.size());
  EXPECT_EQ(std::get<std::string>(o.values.at("case")), "2.1");
  EXPECT_EQ(std::get<std::string>(o.values.at("controller")), "pasmc");
  EXPECT_EQ(number(o, "preview_ms"), 2.0);
  EXPECT_NEAR(number(o, "rise_time_s"), 0.0201234567891, 5e-9 * 0.0201234567891);
  EXPECT_EQ(number(o, "overshoot_pct"), 0.0);
  EXPECT_NEAR(number(o, "peak_voltage_v"), 160.123456789, 5e-9 * 160.123456789);
  EXPECT_NEAR(number(o, "voltage_limited_fraction"), 1.0 / 3.0, 1e-9);
  EXPECT_EQ(std::get<std::string>(o.values.at("scenario")), "case1");
  EXPECT_EQ(std::get<std::string>(o.values.at("note")), "say \"hi\"\\\n\tok\x01");
  EXPECT_EQ(number(o, "samples"), 4001.0);
  EXPECT_EQ(number(o, "dt_s"), 1e-4);
  EXPECT_EQ(std::get<bool>(o.values.at("anti_windup")), true);
  EXPECT_TRUE(is_null(o, "settling_s"));
  EXPECT_NE(json.find("\"rise_time_s\": 0.0201234568"), std::string::npos) << json;  // %.9g
}

TEST(MetricsJson, UndefinedValuesAreNull) {
  const std::string json = metrics_json(Metrics{}, "3", "pi", kNaN);
  const JsonObject o = parse_json(json);
  ASSERT_EQ(o.keys, kKeys);
  for (std::size_t i = 2; i < kKeys.size(); ++i) EXPECT_TRUE(is_null(o, kKeys[i])) << kKeys[i];
}

TEST(MetricsJson, DuplicateExtraKeyThrows) {
  EXPECT_THROW(metrics_json(Metrics{}, "1", "pi", 0.0, {{"peak_iq_a", 1.0}}), std::invalid_argument);
  EXPECT_THROW(metrics_json(Metrics{}, "1", "pi", 0.0, {{"x", 1.0}, {"x", 2.0}}), std::invalid_argument);
}

TEST(MetricsJson, IndependentOfTheCLocale) {
  const char* const candidates[] = {"de_DE.UTF-8", "de_DE.utf8", "fr_FR.UTF-8", "ru_RU.UTF-8"};
  const char* chosen = nullptr;
  for (const char* c : candidates)
    if (std::setlocale(LC_NUMERIC, c) != nullptr) {
      chosen = c;
      break;
    }
  if (chosen == nullptr) GTEST_SKIP() << "no locale with a decimal comma installed";
  Metrics m;
  m.rise_time_s = 0.5;
  const std::string json = metrics_json(m, "1", "pi", 2.5);
  std::ostringstream csv;
  CsvWriter w(csv, {"t_s"});
  w.row({1.5});
  std::setlocale(LC_NUMERIC, "C");
  EXPECT_NE(json.find("\"rise_time_s\": 0.5"), std::string::npos) << json;
  EXPECT_NE(json.find("\"preview_ms\": 2.5"), std::string::npos) << json;
  EXPECT_EQ(csv.str(), "t_s\n1.5\n");
}

namespace {
struct CommaDecimal : std::numpunct<char> {
  char do_decimal_point() const override { return ','; }
  char do_thousands_sep() const override { return '.'; }
  std::string do_grouping() const override { return "\3"; }
};
}  // namespace

TEST(MetricsJson, IndependentOfTheGlobalCppLocale) {
  const std::locale previous = std::locale::global(std::locale(std::locale::classic(), new CommaDecimal));
  Metrics m;
  m.peak_voltage_v = 1234.5;
  const std::string json = metrics_json(m, "1", "pi", 2.5, {{"samples", 40001}});
  std::ostringstream csv;  // picks up the global locale
  CsvWriter w(csv, {"t_s", "n"});
  w.row({1234.5, 40001});
  std::locale::global(previous);
  EXPECT_NE(json.find("\"peak_voltage_v\": 1234.5"), std::string::npos) << json;
  EXPECT_NE(json.find("\"preview_ms\": 2.5"), std::string::npos) << json;
  EXPECT_NE(json.find("\"samples\": 40001"), std::string::npos) << json;
  EXPECT_EQ(csv.str(), "t_s,n\n1234.5,40001\n");
}

TEST(MetricsFormat, NineSignificantDigits) {
  EXPECT_EQ(format_number(0.1), "0.1");
  EXPECT_EQ(format_number(0.0), "0");
  EXPECT_EQ(format_number(-2.5), "-2.5");
  EXPECT_EQ(format_number(1e-20), "1e-20");
  EXPECT_EQ(format_number(123456789012.0), "1.23456789e+11");
  EXPECT_EQ(format_number(1.0 / 3.0), "0.333333333");
  EXPECT_EQ(format_number(kNaN), "nan");
  EXPECT_EQ(format_number(-std::numeric_limits<double>::infinity()), "-inf");
}

// ------------------------------------------------------------ CSV

TEST(MetricsCsv, HeaderRowsAndQuoting) {
  std::ostringstream out;
  CsvWriter w(out, {"t_s", "controller", "flow_lpm", "voltage_limited"});
  w.row({0.0, "pasmc", 35.000000001, true});
  w.row({1e-4, "a,b \"c\"", 1.0 / 3.0, false});
  w.row({2e-4, std::string("pi"), 7, 3u});
  EXPECT_EQ(w.rows_written(), 3u);
  EXPECT_EQ(out.str(),
            "t_s,controller,flow_lpm,voltage_limited\n"
            "0,pasmc,35,1\n"
            "0.0001,\"a,b \"\"c\"\"\",0.333333333,0\n"
            "0.0002,pi,7,3\n");
  EXPECT_THROW(w.row({1.0}), std::invalid_argument);
}
