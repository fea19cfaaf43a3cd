// The closed loop's metrics as running sums (tools/sim: MetricsAccumulator,
// MovingAverageOvershoot, RunMetrics): a run that builds no rows reports exactly what a
// run that keeps its rows does, for every controller and both arithmetics, and each
// running figure equals the same figure over whole columns.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "closed_loop.hpp"

namespace fs = fuelpump::sim;
namespace fc = fuelpump::core;

namespace {

constexpr double kPi = 3.14159265358979323846;

// The moving-average overshoot over whole columns, the running sum and the index
// arithmetic written out as the closed loop had them before it kept no columns.
double column_moving_average_overshoot(const std::vector<double>& t, const std::vector<double>& y,
                                       const fs::StepSpec& st, double window_s, double period_s) {
  const auto n = static_cast<std::size_t>(std::max(1L, std::lround(window_s / period_s)));
  const double dir = st.to_m3_s > st.from_m3_s ? 1.0 : -1.0;
  const double size = std::fabs(st.to_m3_s - st.from_m3_s);
  double sum = 0.0;
  double worst = 0.0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    sum += y[i];
    if (i >= n) sum -= y[i - n];
    if (i + 1 < n || t[i] < st.at_s || t[i] > st.until_s) continue;
    worst = std::fmax(worst, dir * (sum / static_cast<double>(n) - st.to_m3_s) / size * 100.0);
  }
  return worst;
}

fs::StepSpec step(double at, double from, double to, double until) {
  fs::StepSpec s;
  s.at_s = at;
  s.from_m3_s = from;
  s.to_m3_s = to;
  s.until_s = until;
  return s;
}

}  // namespace

// No rows built (no CSV, rows not kept: the plant's and the firmware's fields read
// straight from their state) against a run that keeps its rows: the whole --json
// object and the peak current are equal, for each controller, float and fixed, on a
// case with a step (3) and one with a ramp (1). The rows' own recomputation
// (finish_result, the HIL report's path) is equal too.
TEST(RunMetrics, RowlessRunEqualsTheKeptRowsForEveryControllerAndArith) {
  for (const char* case_id : {"3", "1"}) {
    const fs::Scenario sc = fs::load_scenario(fs::scenario_path_for_case(case_id));
    for (const char* ctrl : {"pi", "smc", "pasmc"}) {
      for (const char* arith : {"float", "fixed"}) {
        SCOPED_TRACE(std::string("case ") + case_id + " " + ctrl + " " + arith);
        fs::RunOptions kept;
        kept.controller = fs::parse_controller(ctrl);
        kept.arith = fs::parse_arith(arith);
        kept.keep_rows = true;
        fs::RunOptions rowless = kept;
        rowless.keep_rows = false;
        const fs::RunResult a = fs::run_closed_loop(sc, kept);
        const fs::RunResult b = fs::run_closed_loop(sc, rowless);
        ASSERT_FALSE(a.rows.empty());
        EXPECT_TRUE(b.rows.empty());
        const std::string ja = fs::run_json(a, case_id, sc.name, ctrl);
        EXPECT_EQ(ja, fs::run_json(b, case_id, sc.name, ctrl));
        EXPECT_EQ(a.max_abs_current_A, b.max_abs_current_A);
        EXPECT_GT(b.max_abs_current_A, 0.0);
        ASSERT_TRUE(b.metrics.peak_iq_a && b.metrics.peak_voltage_v && b.metrics.voltage_limit_v &&
                    b.metrics.voltage_limited_fraction);

        fs::RunResult again;
        again.rows = a.rows;
        again.design = a.design;
        again.duty_clamps = a.duty_clamps;
        again.arith = a.arith;
        again.fixed_counters = a.fixed_counters;
        again.fixed_boundary_counter = a.fixed_boundary_counter;
        const fc::DriveConfig<fs::Scalar> cfg = fs::make_drive_config(kept, nullptr);
        fs::finish_result(again, sc, fs::scenario_plant(sc, kept, cfg));
        EXPECT_EQ(ja, fs::run_json(again, case_id, sc.name, ctrl));
        EXPECT_EQ(a.max_abs_current_A, again.max_abs_current_A);
      }
    }
  }
}

// The ring of the running moving average against the sum over whole columns, bit for
// bit: windows of 1, 7 and 40 samples, and one longer than the run.
TEST(RunMetrics, MovingAverageRingEqualsTheColumnSum) {
  const double dt = 5e-5;
  std::vector<double> t, y;
  for (int i = 0; i < 4000; ++i) {
    t.push_back(i * dt);
    const double x = i * dt;
    // a step at 0.05 s with overshoot and a mesh-like ripple
    y.push_back(x < 0.05 ? 1e-3 : 2e-3 + 4e-4 * std::exp(-(x - 0.05) / 0.01) * std::sin(900.0 * x) +
                                      3e-5 * std::sin(2.0 * kPi * 1300.0 * x));
  }
  const fs::StepSpec st = step(0.05, 1e-3, 2e-3, 0.2);
  for (const double window_s : {dt, 7 * dt, 40 * dt, 5000 * dt}) {
    SCOPED_TRACE(window_s / dt);
    fs::MovingAverageOvershoot m(st, window_s, dt);
    for (std::size_t i = 0; i < t.size(); ++i) m.add(t[i], y[i]);
    const double want = column_moving_average_overshoot(t, y, st, window_s, dt);
    EXPECT_EQ(m.result(), want);
    if (window_s < 1000 * dt) {
      EXPECT_GT(want, 1.0);  // the signal overshoots: a figure that can be wrong
    } else {
      EXPECT_EQ(want, 0.0);  // the window never fills
    }
    EXPECT_EQ(*fs::moving_average_overshoot_pct(t, y, st, window_s, dt), want);
  }
  EXPECT_THROW((void)fs::moving_average_overshoot_pct(t, std::vector<double>(3, 0.0), st, dt, dt),
               std::invalid_argument);
}

// The peak current without a hypot per period equals the largest hypot(id, iq): an
// amplitude that grows by 1e-11 of itself per sample (each sample the new peak, by far
// less than the gate's margin), then falls, with a NaN and then an inf sample.
TEST(RunMetrics, PeakCurrentEqualsTheLargestHypot) {
  fs::Scenario sc;  // no step, no window: only the peak and the series
  fuelpump::plant::PlantParams pp;
  pp.inverter.f_pwm_Hz = 20000.0;
  const double dt = 1.0 / pp.inverter.f_pwm_Hz;
  for (const bool with_inf : {false, true}) {
    fs::RunMetrics m(sc, pp);
    double want = 0.0;
    double amp = 40.0;
    for (int i = 0; i < 3000; ++i) {
      amp *= i < 2000 ? 1.0 + 1e-11 : 1.0 - 1e-4;
      const double a = 0.37 * i;
      double id = amp * std::cos(a), iq = amp * std::sin(a);
      if (i == 2500) id = std::numeric_limits<double>::quiet_NaN();
      if (with_inf && i == 2700) iq = -std::numeric_limits<double>::infinity();
      want = std::fmax(want, std::hypot(id, iq));
      m.add(i * dt, 1e-3, 1e-3, id, iq, 100.0, 150.0, false);
    }
    fs::RunResult r;
    m.finish(r);
    EXPECT_EQ(r.max_abs_current_A, want);
    if (with_inf) {
      EXPECT_TRUE(std::isinf(want));
    } else {
      EXPECT_GT(want, 40.0);
    }
  }
}

// The accumulator refuses what compute_metrics refuses, one sample at a time, and an
// optional series it does not carry is null whatever its samples hold.
TEST(RunMetrics, AccumulatorChecksItsInputs) {
  const fs::MetricsSpec spec{};
  EXPECT_THROW(fs::MetricsAccumulator(spec, 0.0), std::invalid_argument);
  EXPECT_THROW(fs::MetricsAccumulator(spec, -1e-4), std::invalid_argument);
  EXPECT_THROW(fs::MetricsAccumulator(spec, std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
  EXPECT_THROW(fs::MetricsAccumulator(spec, std::numeric_limits<double>::infinity()), std::invalid_argument);

  fs::MetricsAccumulator a(spec, 1e-4);
  EXPECT_THROW((void)a.result(), std::invalid_argument);  // no sample
  a.add({0.0, 1.0, 1.0, 2.0, 3.0, 4.0, true});
  EXPECT_THROW((void)a.result(), std::invalid_argument);  // one sample
  a.add({1e-4, 1.0, 1.0, -5.0, 3.0, 4.0, false});
  EXPECT_THROW(a.add({2.5e-4, 1.0, 1.0, 2.0, 3.0, 4.0, true}), std::invalid_argument);  // a gap
  EXPECT_THROW(a.add({1e-4, 1.0, 1.0, 2.0, 3.0, 4.0, true}), std::invalid_argument);    // time stands still
  const fs::Metrics m = a.result();
  ASSERT_TRUE(m.peak_iq_a && m.voltage_limited_fraction);
  EXPECT_EQ(*m.peak_iq_a, 5.0);
  EXPECT_EQ(*m.voltage_limited_fraction, 0.5);

  fs::MetricsSeries none;
  none.iq_A = none.u_dq_cmd_V = none.u_limit_V = none.voltage_limited = false;
  fs::MetricsAccumulator b(spec, 1e-4, none);
  b.add({0.0, 1.0, 1.0, 2.0, 3.0, 4.0, true});
  b.add({1e-4, 1.0, 1.0, 2.0, 3.0, 4.0, true});
  const fs::Metrics n = b.result();
  EXPECT_FALSE(n.peak_iq_a || n.peak_voltage_v || n.voltage_limit_v || n.voltage_limited_fraction);
}
