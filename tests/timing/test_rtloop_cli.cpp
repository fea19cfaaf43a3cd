// fuelpump-rtloop end to end, briefly, on the no-privilege path.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdio>
#include <regex>
#include <string>

namespace {
struct Result {
  int status;
  std::string out;
};

Result run(const std::string& args) {
  const std::string cmd = std::string(FUELPUMP_RTLOOP_PATH) + " " + args + " 2>/dev/null";
  Result r{-1, {}};
  std::FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  char buf[4096];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof(buf), p)) > 0) r.out.append(buf, n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

long long field(const std::string& json, const std::string& key) {
  const std::regex re("\"" + key + "\": (-?[0-9]+)");
  std::smatch m;
  return std::regex_search(json, m, re) ? std::stoll(m[1].str()) : -1;
}
}  // namespace

TEST(RtloopCli, ReportsEveryPeriodAndMarksTheNoPrivilegePath) {
  for (const char* ctrl : {"pi", "smc", "pasmc"}) {
    const Result r = run(std::string("--duration 0.2 --cpu none --unprivileged --controller ") + ctrl);
    ASSERT_EQ(r.status, 0) << ctrl;
    EXPECT_NE(r.out.find("\"privileged\": false"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find(std::string("\"controller\": \"") + ctrl + "\""), std::string::npos);
    const long long periods = field(r.out, "periods");
    EXPECT_EQ(periods, 4000);
    EXPECT_EQ(field(r.out, "cycles") + field(r.out, "skipped_periods"), periods);
    EXPECT_GT(field(r.out, "slow_cycles"), 0);
  }
}

TEST(RtloopCli, BadArgumentsExitWith2) {
  EXPECT_EQ(run("--controller lqr").status, 2);
  EXPECT_EQ(run("--rate-hz 0").status, 2);
  EXPECT_EQ(run("--frobnicate").status, 2);
}

// Values that used to hang (a saturated timer slack) or be misreported (a spin
// margin that overflowed to a negative time): exit 2 at once.
TEST(RtloopCli, NumbersOutOfRangeExitWith2) {
  EXPECT_EQ(run("--duration 0.2 --cpu none --unprivileged --timer-slack-ns 99999999999999999999").status, 2);
  EXPECT_EQ(run("--duration 0.2 --cpu none --unprivileged --hybrid-spin-us 1e300").status, 2);
  EXPECT_EQ(run("--duration 0.2 --cpu none --unprivileged --priority 3.7").status, 2);
  EXPECT_EQ(run("--help").status, 0);
}
