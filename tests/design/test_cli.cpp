// Command line and config file of fuelpump-design.
#include "fuelpump/design/cli.hpp"
#include "fuelpump/design/report.hpp"

#include <gtest/gtest.h>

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
  EXPECT_NE(cli_error({"--slow-hz", "0"}).find("> 0 Hz"), std::string::npos);
}

TEST(DesignCli, UnknownOptionIsRejected) {
  EXPECT_NE(cli_error({"--gain", "3"}).find("unknown argument '--gain'"), std::string::npos);
}

TEST(DesignCli, MissingValueIsRejected) {
  EXPECT_NE(cli_error({"--r"}).find("missing value"), std::string::npos);
}

TEST(DesignCli, UnreadableConfigIsRejected) {
  EXPECT_NE(cli_error({"--config", "no/such/file.cfg"}).find("cannot open"), std::string::npos);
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

TEST(DesignConfig, LineWithoutEqualsNamesFileAndLine) {
  EXPECT_EQ(config_error("\n\nslow_hz 2000\n").rfind("weights.cfg:3: expected 'key = value'", 0),
            0u);
}
