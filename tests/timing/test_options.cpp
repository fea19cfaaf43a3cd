#include <gtest/gtest.h>

#include <limits>
#include <string>
#include <vector>

#include "fuelpump/cli/cli.hpp"
#include "fuelpump/rt/options.hpp"

namespace rt = fuelpump::rt;

namespace {
bool parse(std::vector<const char*> args, rt::LoopOptions& o, std::vector<std::string>& rest, std::string& err) {
  args.insert(args.begin(), "prog");
  return rt::parse_loop_options(static_cast<int>(args.size()), args.data(), o, rest, err);
}
}  // namespace

TEST(LoopOptions, DefaultsAre20kHzFor10sOnCpu1AtPriority80) {
  const rt::LoopOptions o;
  const rt::PeriodicConfig c = o.periodic();
  EXPECT_EQ(c.period_ns, 50'000);
  EXPECT_EQ(c.periods, 200'000U);
  EXPECT_FALSE(c.hybrid());
  EXPECT_EQ(c.threshold_ns(), 25'000);
  EXPECT_EQ(c.slow_budget(), 50'000);
  const rt::RtThreadConfig t = o.thread();
  EXPECT_EQ(t.cpu, 1);
  EXPECT_EQ(t.priority, 80);
  EXPECT_TRUE(t.lock_memory);
  EXPECT_EQ(t.prefault_stack_bytes, 256U * 1024U);
}

TEST(LoopOptions, ParsesTheSharedSetAndKeepsTheRest) {
  rt::LoopOptions o;
  std::vector<std::string> rest;
  std::string err;
  ASSERT_TRUE(parse({"--duration", "500ms", "--rate-hz=10000", "--controller", "pi", "--cpu", "none", "--priority",
                     "0", "--hybrid-spin-us", "20", "--deadline-threshold-us", "30", "--unprivileged", "--no-mlock"},
                    o, rest, err))
      << err;
  const rt::PeriodicConfig c = o.periodic();
  EXPECT_EQ(c.period_ns, 100'000);
  EXPECT_EQ(c.periods, 5'000U);
  EXPECT_EQ(c.spin_margin_ns, 20'000);
  EXPECT_EQ(c.threshold_ns(), 30'000);
  EXPECT_EQ(o.cpu, -1);
  EXPECT_EQ(o.priority, 0);
  EXPECT_TRUE(o.force_unprivileged);
  EXPECT_FALSE(o.lock_memory);
  EXPECT_EQ(rest, (std::vector<std::string>{"--controller", "pi"}));
}

TEST(LoopOptions, DurationSuffixes) {
  for (const auto& [text, seconds] : std::vector<std::pair<const char*, double>>{
           {"10", 10.0}, {"10s", 10.0}, {"250ms", 0.25}, {"2min", 120.0}, {"5000us", 0.005}}) {
    rt::LoopOptions o;
    std::vector<std::string> rest;
    std::string err;
    ASSERT_TRUE(parse({"--duration", text}, o, rest, err)) << text << ": " << err;
    EXPECT_DOUBLE_EQ(o.duration_s, seconds) << text;
  }
}

TEST(LoopOptions, RejectsBadValues) {
  for (const std::vector<const char*>& args : std::vector<std::vector<const char*>>{
           {"--duration", "ten"}, {"--duration", "-1"}, {"--rate-hz", "0"}, {"--priority", "100"},
           {"--cpu", "x"}, {"--hybrid-spin-us", "50"}, {"--duration"}, {"--duration", "1us"}}) {
    rt::LoopOptions o;
    std::vector<std::string> rest;
    std::string err;
    EXPECT_FALSE(parse(args, o, rest, err)) << args[0];
    EXPECT_FALSE(err.empty());
  }
}

// Numbers that used to slip through: a saturated integer (strtoll gave
// LLONG_MAX, and the loop slept forever), a time too large for the driver's
// int64 ns (llround overflowed to a negative margin), NaN and trailing garbage.
TEST(LoopOptions, RejectsNumbersOutOfRangeOrNotNumbers) {
  for (const std::vector<const char*>& args : std::vector<std::vector<const char*>>{
           {"--timer-slack-ns", "99999999999999999999"}, {"--timer-slack-ns", "-1"},
           {"--timer-slack-ns", "1e3"}, {"--hybrid-spin-us", "1e300"}, {"--deadline-threshold-us", "1e300"},
           {"--slow-budget-us", "nan"}, {"--rate-hz", "1e-300"}, {"--rate-hz", "inf"}, {"--duration", "1e300"},
           {"--prefault-kib", "-1"}, {"--priority", "3.7"}, {"--cpu", "1abc"}, {"--cpu", "4096"}}) {
    rt::LoopOptions o;
    std::vector<std::string> rest;
    std::string err;
    EXPECT_FALSE(parse(args, o, rest, err)) << args[0] << " " << args[1];
    EXPECT_NE(err.find(args[0]), std::string::npos) << "error names the option: " << err;
  }
}

TEST(LoopOptions, AddsToAProgramsParser) {
  CLI::App app{"test", "prog"};
  rt::LoopOptions o;
  std::string mine;
  app.add_option("--mine", mine);
  rt::add_loop_options(app, o);
  const char* argv[] = {"prog", "--mine", "x", "--timer-slack-ns", "1000", "--cpu", "none", "--no-dma-latency"};
  EXPECT_EQ(fuelpump::cli::parse(app, 8, argv), -1);
  EXPECT_EQ(mine, "x");
  EXPECT_EQ(o.timer_slack_ns, 1000);
  EXPECT_EQ(o.cpu, -1);
  EXPECT_FALSE(o.dma_latency_zero);
  EXPECT_TRUE(rt::loop_options_error(o).empty());
}

TEST(StrictNumbers, IntegerThatDoesNotFitIsAnError) {
  long long n = 0;
  EXPECT_FALSE(rt::parse_int("99999999999999999999", n));
  EXPECT_FALSE(rt::parse_int("-99999999999999999999", n));
  EXPECT_TRUE(rt::parse_int("-9223372036854775808", n));
  EXPECT_EQ(n, std::numeric_limits<long long>::min());
}
