#include <gtest/gtest.h>

#include <string>
#include <vector>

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
