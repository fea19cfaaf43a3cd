#include <gtest/gtest.h>

#include <sstream>
#include <string>

#include "fuelpump/rt/report.hpp"
#include "scripted_clock.hpp"

namespace rt = fuelpump::rt;

namespace {
rt::LoopStats sample_stats() {
  rt::test::ScriptedClock clock;
  clock.wake_latency_ns = [](std::uint64_t i) { return static_cast<std::int64_t>(i % 40U) * 1'000; };
  rt::PeriodicConfig cfg;
  cfg.periods = 1'000;
  rt::LoopStats st;
  rt::run_periodic_with_clock(clock, cfg, st, [&](rt::StepContext& c) {
    c.slow = c.cycle % 10U == 9U;
    clock.t_ns += c.slow ? 4'000 : 1'000;
  });
  return st;
}

bool balanced(const std::string& s) {
  int depth = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (in_string) {
      if (s[i] == '\\') ++i;
      else if (s[i] == '"') in_string = false;
    } else if (s[i] == '"') {
      in_string = true;
    } else if (s[i] == '{') {
      ++depth;
    } else if (s[i] == '}') {
      if (--depth < 0) return false;
    }
  }
  return depth == 0 && !in_string;
}
}  // namespace

TEST(Report, JsonCarriesThePrivilegeFlagAndTheCounts) {
  const rt::LoopStats st = sample_stats();
  rt::ReportContext ctx;
  ctx.tool = "test \"quoted\"";
  ctx.thread.privileged = false;
  ctx.periodic.periods = 1'000;
  ctx.app = {{"controller", rt::json_string("pasmc")}};
  std::ostringstream os;
  rt::write_json_report(os, ctx, st);
  const std::string j = os.str();
  EXPECT_TRUE(balanced(j)) << j;
  EXPECT_NE(j.find("\"privileged\": false"), std::string::npos);
  EXPECT_NE(j.find("\"periods\": 1000"), std::string::npos);
  EXPECT_NE(j.find("\"cycles\": " + std::to_string(st.cycles)), std::string::npos);
  EXPECT_NE(j.find("\"latency_us\": {\"count\": " + std::to_string(st.cycles)), std::string::npos);
  EXPECT_NE(j.find("\"controller\": \"pasmc\""), std::string::npos);
  EXPECT_NE(j.find("test \\\"quoted\\\""), std::string::npos);
}

TEST(Report, CsvBinsAddUpToEachHistogram) {
  const rt::LoopStats st = sample_stats();
  std::ostringstream os;
  rt::write_histogram_csv(os, st);
  std::istringstream is(os.str());
  std::string line;
  std::getline(is, line);
  EXPECT_EQ(line, "histogram,lower_us,upper_us,count");
  std::uint64_t latency = 0, exec_slow = 0;
  std::size_t rows = 0;
  while (std::getline(is, line)) {
    ++rows;
    const std::size_t last = line.rfind(',');
    const std::uint64_t n = std::stoull(line.substr(last + 1U));
    if (line.rfind("latency,", 0) == 0) latency += n;
    if (line.rfind("exec_slow_cycle,", 0) == 0) exec_slow += n;
  }
  EXPECT_EQ(rows, 5U * rt::Histogram::kBins);
  EXPECT_EQ(latency, st.cycles);
  EXPECT_EQ(exec_slow, st.slow_cycles);
}
