// Command line and config file of fuelpump-design.
#include "fuelpump/design/cli.hpp"
#include "fuelpump/design/report.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>

namespace fd = fuelpump::design;

namespace {

std::string cli_error(const std::vector<std::string>& args) {
  try {
    (void)fd::parse_cli(args);
  } catch (const fd::CliError& e) {
    return e.what();
  }
  return "<accepted>";
}

std::string config_error(const std::string& text) {
  std::istringstream in(text);
  fd::DesignSpec spec;
  try {
    fd::apply_config(in, "weights.cfg", spec);
  } catch (const fd::CliError& e) {
    return e.what();
  }
  return "<accepted>";
}

}  // namespace

TEST(DesignCli, NoArgumentsGiveTheDefaultSpec) {
  const fd::CliOptions o = fd::parse_cli({});
  const fd::DesignSpec d;
  EXPECT_EQ(o.spec.slow_period_s, d.slow_period_s);
  EXPECT_EQ(o.spec.preview_s, d.preview_s);
  EXPECT_EQ(o.spec.Qe, d.Qe);
  EXPECT_EQ(o.spec.Qz, d.Qz);
  EXPECT_EQ(o.spec.R, d.R);
  EXPECT_FALSE(o.json || o.bandwidth_check || o.help || o.header_path.has_value());
}

TEST(DesignCli, OptionsSetEveryDesignValue) {
  const fd::CliOptions o = fd::parse_cli({"--slow-hz", "4000", "--preview-ms", "3", "--qe",
                                          "1,2", "--qz", "3, 4, 5", "--r=6,7e-9"});
  EXPECT_EQ(o.spec.slow_period_s, 1.0 / 4000.0);
  EXPECT_EQ(o.spec.preview_s, 3e-3);
  EXPECT_EQ(o.spec.Qe, (std::array<double, 2>{1, 2}));
  EXPECT_EQ(o.spec.Qz, (std::array<double, 3>{3, 4, 5}));
  EXPECT_EQ(o.spec.R, (std::array<double, 2>{6, 7e-9}));
}

TEST(DesignCli, DefaultSlowRateGivesTheDefaultPeriodExactly) {
  EXPECT_EQ(fd::parse_cli({"--slow-hz", "2000"}).spec.slow_period_s, fd::DesignSpec{}.slow_period_s);
}

TEST(DesignCli, FlagsAreRecognised) {
  const fd::CliOptions o = fd::parse_cli({"--json", "--bandwidth-check", "--header", "x.hpp"});
  EXPECT_TRUE(o.json);
  EXPECT_TRUE(o.bandwidth_check);
  EXPECT_EQ(o.header_path.value_or(""), "x.hpp");
}

TEST(DesignCli, RegenerateCommandIsTheOneTheStalenessTestExpects) {
  EXPECT_EQ(fd::parse_cli({"--header", fd::kDefaultHeaderPath}).command_line,
            std::string(fd::kDefaultHeaderCommand));
}

TEST(DesignCli, BadNumberIsRejected) {
  EXPECT_NE(cli_error({"--qe", "1,x"}).find("bad number 'x'"), std::string::npos);
}

TEST(DesignCli, WrongNumberOfWeightsIsRejected) {
  EXPECT_NE(cli_error({"--qz", "1,2"}).find("expected 3"), std::string::npos);
}

TEST(DesignCli, NonPositiveRateIsRejected) {
  EXPECT_EQ(cli_error({"--slow-hz", "0"}).rfind("--slow-hz: '0' is outside [100, 20000]", 0), 0u);
}

// The slow loop's physical range, 100 Hz .. 20 kHz: inclusive ends, and a rate
// outside is a bad argument naming the option (it used to reach the design and fail
// there with exit 1, or produce a 1e300 s period).
TEST(DesignCli, SlowRateOutsideItsPhysicalRangeIsRejected) {
  for (const char* hz : {"1e-300", "99.9", "20000.5", "1e300", "-2000"}) {
    SCOPED_TRACE(hz);
    EXPECT_EQ(cli_error({"--slow-hz", hz}).rfind("--slow-hz: '" + std::string(hz) + "' is outside [100, 20000]", 0),
              0u);
    EXPECT_EQ(cli_error({std::string("--slow-hz=") + hz}).rfind("--slow-hz: ", 0), 0u);
  }
  for (const char* hz : {"nan", "inf", "2e3x", ""}) {
    SCOPED_TRACE(hz);
    EXPECT_EQ(cli_error({"--slow-hz", hz}).rfind("--slow-hz: ", 0), 0u);
  }
  EXPECT_EQ(fd::parse_cli({"--slow-hz", "100"}).spec.slow_period_s, 1.0 / 100.0);
  EXPECT_EQ(fd::parse_cli({"--slow-hz=20000"}).spec.slow_period_s, 1.0 / 20000.0);
}

TEST(DesignCli, UnknownOptionIsRejected) {
  const std::string e = cli_error({"--gain", "3"});
  EXPECT_NE(e.find("not expected"), std::string::npos) << e;
  EXPECT_NE(e.find("--gain"), std::string::npos) << e;
}

TEST(DesignCli, MissingValueIsRejected) {
  EXPECT_EQ(cli_error({"--r"}).rfind("--r: 1 required a,b missing", 0), 0u);
  EXPECT_EQ(cli_error({"--slow-hz", "--json"}).rfind("--slow-hz: ", 0), 0u);
}

TEST(DesignCli, FlagTakesNoOtherValue) {
  EXPECT_NE(cli_error({"--json=x"}).find("--json"), std::string::npos);
}

TEST(DesignCli, UnreadableConfigIsRejected) {
  EXPECT_EQ(cli_error({"--config", "no/such/file.cfg"}).rfind("--config: 'no/such/file.cfg': no such file", 0), 0u);
  // A device or a directory would be read forever or fail late: refused up front.
  EXPECT_EQ(cli_error({"--config", "/dev/null"}).rfind("--config: '/dev/null' is not a regular file", 0), 0u);
  EXPECT_EQ(cli_error({"--config=."}).rfind("--config: '.' is not a regular file", 0), 0u);
}

TEST(DesignCli, ApplyConfigFileNamesAnUnreadablePath) {
  fd::DesignSpec s;
  try {
    fd::apply_config_file("no/such/file.cfg", s);
    ADD_FAILURE() << "accepted";
  } catch (const fd::CliError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot open 'no/such/file.cfg'"), std::string::npos) << e.what();
  }
}

TEST(DesignCli, EmptyHeaderPathIsRejected) {
  EXPECT_EQ(cli_error({"--header", ""}).rfind("--header: empty path", 0), 0u);
}

TEST(DesignCli, HelpIsRecognised) {
  EXPECT_TRUE(fd::parse_cli({"--help"}).help);
  EXPECT_TRUE(fd::parse_cli({"-h"}).help);
}

TEST(DesignCli, ALaterOptionWinsAlsoOverAnEarlierConfig) {
  const std::string path = testing::TempDir() + "design_cli_order_" + std::to_string(::getpid()) + ".cfg";
  {
    std::ofstream out(path);
    out << "slow_hz = 1000\nqe = 5, 6\n";
  }
  const fd::CliOptions a = fd::parse_cli({"--slow-hz", "4000", "--config", path});
  EXPECT_EQ(a.spec.slow_period_s, 1e-3);
  EXPECT_EQ(a.spec.Qe, (std::array<double, 2>{5, 6}));
  const fd::CliOptions b = fd::parse_cli({"--config=" + path, "--slow-hz=4000", "--qe", "7,8"});
  EXPECT_EQ(b.spec.slow_period_s, 1.0 / 4000.0);
  EXPECT_EQ(b.spec.Qe, (std::array<double, 2>{7, 8}));
  const fd::CliOptions c = fd::parse_cli({"--r", "1,2", "--r", "3,4", "--header", "a.hpp", "--header=b.hpp"});
  EXPECT_EQ(c.spec.R, (std::array<double, 2>{3, 4}));
  EXPECT_EQ(c.header_path.value_or(""), "b.hpp");
  std::remove(path.c_str());
}

TEST(DesignCli, EveryValueOptionTakesTheKeyEqualsValueForm) {
  const fd::CliOptions o = fd::parse_cli(
      {"--slow-hz=4000", "--preview-ms=3", "--qe=1,2", "--qz=3,4,5", "--r=6,7", "--header=x.hpp"});
  EXPECT_EQ(o.spec.slow_period_s, 1.0 / 4000.0);
  EXPECT_EQ(o.spec.preview_s, 3e-3);
  EXPECT_EQ(o.spec.Qe, (std::array<double, 2>{1, 2}));
  EXPECT_EQ(o.spec.Qz, (std::array<double, 3>{3, 4, 5}));
  EXPECT_EQ(o.spec.R, (std::array<double, 2>{6, 7}));
  EXPECT_EQ(o.header_path.value_or(""), "x.hpp");
}

TEST(DesignConfig, KeysCommentsAndBlankLinesAreRead) {
  std::istringstream in(
      "# tuning of 2024-05\n"
      "\n"
      "slow_hz = 1000   # 1 kHz\n"
      "preview_ms=4\n"
      "qe = 5e3, 6e3\n"
      "qz = 1,2,3\n"
      "r = 1e-5, 1e-11\n");
  fd::DesignSpec s;
  fd::apply_config(in, "weights.cfg", s);
  EXPECT_EQ(s.slow_period_s, 1e-3);
  EXPECT_EQ(s.preview_s, 4e-3);
  EXPECT_EQ(s.Qe, (std::array<double, 2>{5e3, 6e3}));
  EXPECT_EQ(s.Qz, (std::array<double, 3>{1, 2, 3}));
  EXPECT_EQ(s.R, (std::array<double, 2>{1e-5, 1e-11}));
}

TEST(DesignConfig, UnknownKeyNamesFileAndLine) {
  EXPECT_EQ(config_error("# c\nqe = 1,2\nqx = 3\n").rfind("weights.cfg:3: unknown key 'qx'", 0),
            0u);
}

TEST(DesignConfig, BadNumberNamesFileAndLine) {
  EXPECT_EQ(config_error("r = 1e-6, 1e-1.2\n").rfind("weights.cfg:1: r: bad number '1e-1.2'", 0),
            0u);
}

// The same physical range in the config file, naming file, line and key.
TEST(DesignConfig, SlowRateOutsideItsPhysicalRangeNamesFileAndLine) {
  EXPECT_EQ(config_error("qe = 1,2\nslow_hz = 1e-300\n")
                .rfind("weights.cfg:2: slow_hz: slow-loop rate 1e-300 Hz is outside [100, 20000] Hz", 0),
            0u);
  EXPECT_EQ(config_error("slow_hz = 99.9\n").rfind("weights.cfg:1: slow_hz: slow-loop rate 99.9 Hz is outside", 0),
            0u);
  EXPECT_EQ(config_error("slow_hz = 20001\n").rfind("weights.cfg:1: slow_hz: slow-loop rate 20001 Hz is outside", 0),
            0u);
  EXPECT_EQ(config_error("slow_hz = 100\n"), "<accepted>");
  EXPECT_EQ(config_error("slow_hz = 20000\n"), "<accepted>");
}

TEST(DesignConfig, LineWithoutEqualsNamesFileAndLine) {
  EXPECT_EQ(config_error("\n\nslow_hz 2000\n").rfind("weights.cfg:3: expected 'key = value'", 0),
            0u);
}
