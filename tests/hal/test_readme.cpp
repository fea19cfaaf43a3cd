// hal/protocol/README.md is generated from the DBC: fail while it is out of date.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "dbc.hpp"
#include "readme.hpp"

namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

TEST(ProtocolReadme, MatchesDbc) {
  const std::string dir = FUELPUMP_PROTOCOL_DIR;
  fuelpump::protocol::dbc::File f;
  std::string error;
  ASSERT_TRUE(fuelpump::protocol::dbc::load(dir + "/fuelpump.dbc", &f, &error)) << error;
  const std::string tmpl = slurp(dir + "/README.md.in");
  ASSERT_FALSE(tmpl.empty());
  const std::string want = fuelpump::protocol::render_readme(f, tmpl);
  const std::string have = slurp(dir + "/README.md");
  EXPECT_TRUE(want == have) << "hal/protocol/README.md is out of date; regenerate it with\n"
                            << "  cmake --build <build-dir> --target fuelpump_protocol_readme";
}

TEST(ProtocolReadme, DescribesEveryFrame) {
  const std::string page = slurp(std::string(FUELPUMP_PROTOCOL_DIR) + "/README.md");
  for (const char* s : {"### 100 PwmCommand", "### 101 SensorFrame", "### 200 FuelCommand", "### 201 DriveControl",
                        "### 300 TelemetryFlow", "### 301 TelemetryCurrents", "### 302 TelemetryStatus"}) {
    EXPECT_NE(page.find(s), std::string::npos) << s;
  }
  for (const char* p : {"@NODES@", "@MESSAGE_TABLE@", "@MESSAGE_DETAILS@"}) {
    EXPECT_EQ(page.find(p), std::string::npos) << "placeholder left in the page: " << p;
  }
}
