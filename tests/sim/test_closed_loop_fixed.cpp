// The paper's cases with the fixed-point core (--arith fixed) against the float
// core in the same process: the targets of issue 10 ("Targets"), the float
// figures taken from the same test run, never written down here.
#include <gtest/gtest.h>
#include <unistd.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <tuple>

#include "closed_loop.hpp"

namespace fs = fuelpump::sim;
namespace fc = fuelpump::core;
using fuelpump::app::Arith;

namespace {

constexpr auto kPi = fc::ControllerKind::kPi;
constexpr auto kSmc = fc::ControllerKind::kSmc;
constexpr auto kPasmc = fc::ControllerKind::kPasmc;

const fs::RunResult& run(const std::string& case_id, fc::ControllerKind c, Arith a) {
  static std::map<std::tuple<std::string, fc::ControllerKind, Arith>, fs::RunResult> cache;
  const auto k = std::make_tuple(case_id, c, a);
  auto it = cache.find(k);
  if (it == cache.end()) {
    fs::RunOptions o;
    o.controller = c;
    o.arith = a;
    it = cache.emplace(k, fs::run_closed_loop(fs::load_scenario(fs::scenario_path_for_case(case_id)), o)).first;
  }
  return it->second;
}

// |fixed - float| <= rel * |float|
::testing::AssertionResult within(double fixed, double flt, double rel, const char* what) {
  if (std::fabs(fixed - flt) <= rel * std::fabs(flt)) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << what << ": fixed " << fixed << " vs float " << flt << " (allowed "
                                       << rel * 100.0 << " %)";
}

// Peak-to-peak of a column over the scenario's steady-state window.
double steady_p2p(const fs::RunResult& r, const fs::Scenario& sc, double fs::TraceRow::*col) {
  double lo = 1e300, hi = -1e300;
  for (const fs::TraceRow& w : r.rows) {
    if (w.t_s < sc.metrics.window->from_s || w.t_s > sc.metrics.window->to_s) continue;
    lo = std::min(lo, w.*col);
    hi = std::max(hi, w.*col);
  }
  return hi - lo;
}

const char* const kCases[] = {"1", "2.1", "2.2", "3"};

}  // namespace

TEST(FixedCase3, PasmcMeetsThePapersFiguresAndTracksFloat) {
  const fs::Metrics& x = run("3", kPasmc, Arith::kFixed).metrics;
  const fs::Metrics& f = run("3", kPasmc, Arith::kFloat).metrics;
  ASSERT_TRUE(x.mean_abs_rel_err_pct && x.max_abs_rel_err_pct && x.rise_time_s && f.rise_time_s);
  EXPECT_LE(*x.mean_abs_rel_err_pct, 0.439);
  EXPECT_LE(*x.max_abs_rel_err_pct, 0.567);
  EXPECT_LT(*x.rise_time_s, 0.023);
  EXPECT_TRUE(within(*x.mean_abs_rel_err_pct, *f.mean_abs_rel_err_pct, 0.10, "mean error"));
  EXPECT_TRUE(within(*x.max_abs_rel_err_pct, *f.max_abs_rel_err_pct, 0.10, "max error"));
  EXPECT_TRUE(within(*x.rise_time_s, *f.rise_time_s, 0.02, "rise time"));
}

TEST(FixedCases, PasmcMeanErrorAtMostHalfAPercent) {
  for (const char* id : {"1", "2.1", "2.2"}) {
    const fs::Metrics& x = run(id, kPasmc, Arith::kFixed).metrics;
    ASSERT_TRUE(x.mean_abs_rel_err_pct) << id;
    EXPECT_LE(*x.mean_abs_rel_err_pct, 0.5) << "case " << id;
  }
}

// Every controller, every case: rise time, max and mean error within 10 % of
// float's (none of them needs a stated exception today).
TEST(FixedCases, EveryControllerWithinTenPercentOfFloat) {
  for (const char* id : kCases) {
    for (fc::ControllerKind c : {kPi, kSmc, kPasmc}) {
      SCOPED_TRACE(std::string("case ") + id + " " + fs::controller_name(c));
      const fs::Metrics& x = run(id, c, Arith::kFixed).metrics;
      const fs::Metrics& f = run(id, c, Arith::kFloat).metrics;
      ASSERT_EQ(x.rise_time_s.has_value(), f.rise_time_s.has_value());  // SMC never reaches 90 % in Case 3
      if (f.rise_time_s) {
        EXPECT_TRUE(within(*x.rise_time_s, *f.rise_time_s, 0.10, "rise time"));
      }
      ASSERT_TRUE(x.max_abs_rel_err_pct && f.max_abs_rel_err_pct && x.mean_abs_rel_err_pct && f.mean_abs_rel_err_pct);
      EXPECT_TRUE(within(*x.max_abs_rel_err_pct, *f.max_abs_rel_err_pct, 0.10, "max error"));
      EXPECT_TRUE(within(*x.mean_abs_rel_err_pct, *f.mean_abs_rel_err_pct, 0.10, "mean error"));
    }
  }
}

// No limit cycle of the integer arithmetic: over each case's steady window the
// peak-to-peak of iq and of the flowmeter reading stays within 10 % of float's.
// The one stated exception: PASMC's iq, whose steady peak-to-peak is 0.014-0.047 A
// in float, of the order of float32's own rounding of the current loop (ulp 1e-6 A
// at 10 A, amplified by the loop gains): the fixed core's is lower (8-28 % below
// float's on this plant, 2 RK4 substeps), never higher. There the bound is one-sided
// (at most 10 % above float's: a limit cycle would raise it) with a floor at half
// float's (a frozen or dead current would not pass either).
TEST(FixedCases, NoLimitCycleInTheSteadyWindow) {
  for (const char* id : kCases) {
    const fs::Scenario sc = fs::load_scenario(fs::scenario_path_for_case(id));
    ASSERT_TRUE(sc.metrics.window) << id;
    for (fc::ControllerKind c : {kPi, kSmc, kPasmc}) {
      SCOPED_TRACE(std::string("case ") + id + " " + fs::controller_name(c));
      const fs::RunResult& x = run(id, c, Arith::kFixed);
      const fs::RunResult& f = run(id, c, Arith::kFloat);
      const double iq_x = steady_p2p(x, sc, &fs::TraceRow::iq_A), iq_f = steady_p2p(f, sc, &fs::TraceRow::iq_A);
      const double q_x = steady_p2p(x, sc, &fs::TraceRow::flowmeter_m3_s);
      const double q_f = steady_p2p(f, sc, &fs::TraceRow::flowmeter_m3_s);
      std::printf("p2p case %-3s %-5s iq fixed %.6g float %.6g A, flowmeter fixed %.6g float %.6g L/min\n", id,
                  fs::controller_name(c), iq_x, iq_f, q_x * 6e4, q_f * 6e4);
      if (c == kPasmc) {
        EXPECT_LE(iq_x, 1.10 * iq_f) << "iq peak-to-peak above float's";
        EXPECT_GE(iq_x, 0.50 * iq_f) << "iq peak-to-peak below half float's";
      } else {
        EXPECT_TRUE(within(iq_x, iq_f, 0.10, "iq peak-to-peak"));
      }
      EXPECT_TRUE(within(q_x, q_f, 0.10, "flowmeter peak-to-peak"));
    }
  }
}

TEST(FixedCases, NoSaturationInTheNominalCases) {
  for (const char* id : kCases) {
    for (fc::ControllerKind c : {kPi, kSmc, kPasmc}) {
      const fs::RunResult& x = run(id, c, Arith::kFixed);
      ASSERT_TRUE(x.fixed_counters && x.fixed_boundary_counter);
      EXPECT_EQ(x.fixed_counters->total(), 0U) << "case " << id << " " << fs::controller_name(c);
      EXPECT_TRUE(x.fixed_boundary_counter->clean());
      EXPECT_EQ(x.safe_stops, 0U);
    }
  }
  EXPECT_FALSE(run("3", kPasmc, Arith::kFloat).fixed_counters);  // float: no counters to report
}

// The fixed core keeps the limits as float does.
TEST(FixedCase3, LimitsAreRespected) {
  const fs::RunResult& r = run("3", kPasmc, Arith::kFixed);
  EXPECT_LE(r.max_abs_current_A, 1.05 * 60.0);
  for (const fs::TraceRow& w : r.rows) {
    ASSERT_LE(std::hypot(w.ud_V, w.uq_V), w.u_limit_V * (1.0 + 1e-6)) << w.t_s;
  }
  EXPECT_EQ(r.duty_clamps, 0U);
}

TEST(FixedDeterminism, TwoRunsGiveBitIdenticalCsv) {
  const fs::Scenario sc = fs::load_scenario(fs::scenario_path_for_case("3"));
  fs::RunOptions o;
  o.arith = Arith::kFixed;
  std::ostringstream a, b;
  fs::write_trace_csv(a, fs::run_closed_loop(sc, o), "pasmc");
  fs::write_trace_csv(b, fs::run_closed_loop(sc, o), "pasmc");
  EXPECT_GT(a.str().size(), 100000U);
  EXPECT_EQ(a.str(), b.str());
  // and it is not the float run
  fs::RunOptions of;
  std::ostringstream c;
  fs::write_trace_csv(c, fs::run_closed_loop(sc, of), "pasmc");
  EXPECT_NE(a.str(), c.str());
}

// A configuration the fixed formats cannot hold is a bad input with a clear
// error, not a silently clipped gain (currents are Q24: +-128 A).
TEST(FixedConfig, ConstantsOutsideTheFormatsAreRejected) {
  const fs::Scenario sc = fs::load_scenario(fs::scenario_path_for_case("1"));
  fs::RunOptions o;
  o.arith = Arith::kFixed;
  o.drive.limits.current_max_A = 400.0F;  // Imax^2 = 1.6e5 A^2 is beyond Q18
  try {
    (void)fs::run_closed_loop(sc, o);
    FAIL() << "expected BadRunInput";
  } catch (const fs::BadRunInput& e) {
    EXPECT_NE(std::string(e.what()).find("fixed-point"), std::string::npos) << e.what();
  }
  o.arith = Arith::kFloat;  // the float core takes it
  EXPECT_NO_THROW((void)fs::run_closed_loop(sc, o));
}

TEST(FixedJson, SaturationPerStageInJson) {
  const std::string x = fs::run_json(run("3", kPasmc, Arith::kFixed), "3", "case3", "pasmc");
  EXPECT_NE(x.find("\"arith\": \"fixed\""), std::string::npos) << x;
  for (const char* stage : {"config", "measure", "observer", "delay", "current_loop", "xy", "modulator", "reference",
                            "slow_loop", "float_boundary"}) {
    EXPECT_NE(x.find(std::string("\"") + stage + "\": {\"saturated\": 0, \"div_by_zero\": 0, \"nan_input\": 0, "
                                                    "\"domain\": 0}"),
              std::string::npos)
        << stage << ": " << x;
  }
  EXPECT_NE(x.find("\"total\": 0}"), std::string::npos) << x;
  const std::string f = fs::run_json(run("3", kPasmc, Arith::kFloat), "3", "case3", "pasmc");
  EXPECT_NE(f.find("\"arith\": \"float\""), std::string::npos) << f;
  EXPECT_NE(f.find("\"saturation\": null}"), std::string::npos) << f;
}

TEST(FixedCli, ArithOptionIsCheckedAndReachesTheRun) {
  const std::string out = ::testing::TempDir() + "fuelpump_sim_arith_out_" + std::to_string(::getpid()) + ".txt";
  const std::string err = ::testing::TempDir() + "fuelpump_sim_arith_err_" + std::to_string(::getpid()) + ".txt";
  const auto sim = [&](const std::string& args) {
    const std::string cmd = std::string("timeout 120 \"") + FUELPUMP_SIM_EXE + "\" " + args + " > \"" + out +
                            "\" 2> \"" + err + "\"";
    const int status = std::system(cmd.c_str());
    std::ifstream o(out), e(err);
    std::stringstream so, se;
    so << o.rdbuf();
    se << e.rdbuf();
    return std::make_tuple(WIFEXITED(status) ? WEXITSTATUS(status) : -1, so.str(), se.str());
  };
  const auto [rc_bad, out_bad, err_bad] = sim("--case 3 --arith double");
  EXPECT_EQ(rc_bad, 2);
  EXPECT_NE(err_bad.find("--arith"), std::string::npos) << err_bad;
  const auto [rc, text, e] = sim("--case 3 --arith fixed --json");
  ASSERT_EQ(rc, 0) << e;
  EXPECT_NE(text.find("\"arith\": \"fixed\""), std::string::npos) << text;
  EXPECT_NE(text.find("\"total\": 0}"), std::string::npos) << text;
}
