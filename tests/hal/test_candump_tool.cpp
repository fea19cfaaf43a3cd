// fuelpump-candump (hal/linux/tools): candump -L over the UDP transport.
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <string>
#include <thread>

#include "fuelpump/hal/candump_log.hpp"
#include "fuelpump/hal/udp_bus.hpp"
#include "fuelpump/protocol/protocol.hpp"

namespace fh = fuelpump::hal;
namespace fp = fuelpump::protocol;

namespace {

std::uint16_t free_port() {
  std::string err;
  auto b = fh::UdpBus::open(fh::UdpEndpoint{}, {}, &err);
  return b ? b->local_port() : 0;
}

int exit_code(int status) { return WIFEXITED(status) ? WEXITSTATUS(status) : -1; }

}  // namespace

TEST(CandumpTool, LogsUdpTrafficInCandumpFormat) {
  const std::uint16_t port = free_port();
  ASSERT_NE(port, 0);
  const std::string ready = ::testing::TempDir() + "fuelpump_candump_ready_" + std::to_string(::getpid());
  std::remove(ready.c_str());
  const std::string cmd = std::string(FUELPUMP_CANDUMP_EXE) + " udp:127.0.0.1:" + std::to_string(port) +
                          " -n 3 -T 5000 --ready-file " + ready;
  std::FILE* p = ::popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  for (int i = 0; i < 500 && ::access(ready.c_str(), F_OK) != 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_EQ(::access(ready.c_str(), F_OK), 0) << "tool did not open its bus";
  fh::UdpEndpoint ep;
  ep.peers = {port};
  std::string err;
  auto tx = fh::UdpBus::open(ep, {}, &err);
  ASSERT_NE(tx, nullptr) << err;
  fh::CanFrame frames[3];
  fp::encode(fp::FuelCommand{56.0F, 10.0F}, 3, frames[0]);
  fp::SensorFrame s{};
  s.frame_counter = 9;
  fp::encode(s, frames[1]);
  fp::encode(fp::TelemetryCurrents{1.0F, 2.0F, 3.0F, 4.0F}, frames[2]);
  for (const fh::CanFrame& f : frames) ASSERT_TRUE(tx->send(f));
  char line[512];
  for (const fh::CanFrame& f : frames) {
    ASSERT_NE(std::fgets(line, sizeof line, p), nullptr);
    fh::CandumpRecord r;
    ASSERT_TRUE(fh::parse_candump_line(line, &r, &err)) << err << ": " << line;
    EXPECT_EQ(r.iface, "vcan0") << "UDP logs look like vcan0 logs";
    EXPECT_TRUE(fh::same_frame(r.frame, f)) << line;
  }
  EXPECT_EQ(std::fgets(line, sizeof line, p), nullptr) << "stops after -n 3";
  EXPECT_EQ(exit_code(::pclose(p)), 0);
  std::remove(ready.c_str());
}

TEST(CandumpTool, ErrorsAndTimeout) {
  std::FILE* p = ::popen((std::string(FUELPUMP_CANDUMP_EXE) + " udp:nohost:1 2>&1").c_str(), "r");
  ASSERT_NE(p, nullptr);
  char line[512] = {};
  ASSERT_NE(std::fgets(line, sizeof line, p), nullptr);
  EXPECT_NE(std::string(line).find("not a dotted IPv4"), std::string::npos) << line;
  while (std::fgets(line, sizeof line, p) != nullptr) {
  }
  EXPECT_EQ(exit_code(::pclose(p)), 1);
  p = ::popen((std::string(FUELPUMP_CANDUMP_EXE) + " 2>&1").c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string all;
  while (std::fgets(line, sizeof line, p) != nullptr) all += line;  // read it all: no SIGPIPE
  EXPECT_NE(all.find("no bus given"), std::string::npos) << all;
  EXPECT_EQ(exit_code(::pclose(p)), 2);
  // -T: ends quietly when nothing arrives
  const auto t0 = std::chrono::steady_clock::now();
  p = ::popen((std::string(FUELPUMP_CANDUMP_EXE) + " udp:127.0.0.1:0 -T 100").c_str(), "r");
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(std::fgets(line, sizeof line, p), nullptr);
  EXPECT_EQ(exit_code(::pclose(p)), 0);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(5));
}

// Bad numbers used to pass: "-n abc" and "-T abc" ran as 0 (exit 0), -T 2147484
// overflowed the int microsecond timeout (and waited forever), "--id zz" filtered
// on identifier 0. Each is now exit 2 at once, with the option named.
TEST(CandumpTool, BadNumbersAreUsageErrors) {
  for (const char* args : {"-n abc", "-T abc", "-T 2147484", "-T -5", "-n 3.7", "--id zz", "--id 20000000",
                           "--id 0x"}) {
    const auto t0 = std::chrono::steady_clock::now();
    // timeout(1): a hang (as -T 2147484 did) fails the test instead of stalling it.
    std::FILE* p =
        ::popen(("timeout 10 " + std::string(FUELPUMP_CANDUMP_EXE) + " udp:127.0.0.1:0 " + args + " 2>&1").c_str(), "r");
    ASSERT_NE(p, nullptr);
    std::string all;
    char line[512];
    while (std::fgets(line, sizeof line, p) != nullptr) all += line;
    EXPECT_EQ(exit_code(::pclose(p)), 2) << args << ": " << all;
    const std::string option = std::string(args).substr(0, std::string(args).find(' '));
    EXPECT_NE(all.find(option + ":"), std::string::npos) << "names the option: " << all;
    EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(5)) << args;
  }
}

TEST(CandumpTool, IdFilterTakesHexWithOrWithout0x) {
  const std::uint16_t port = free_port();
  ASSERT_NE(port, 0);
  const std::string ready = ::testing::TempDir() + "fuelpump_candump_idready_" + std::to_string(::getpid());
  std::remove(ready.c_str());
  const std::string cmd = std::string(FUELPUMP_CANDUMP_EXE) + " udp:127.0.0.1:" + std::to_string(port) +
                          " -n 2 -T 5000 --id 0x1a0 --id 1A1 --ready-file " + ready;
  std::FILE* p = ::popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  for (int i = 0; i < 500 && ::access(ready.c_str(), F_OK) != 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_EQ(::access(ready.c_str(), F_OK), 0) << "tool did not open its bus";
  fh::UdpEndpoint ep;
  ep.peers = {port};
  std::string err;
  auto tx = fh::UdpBus::open(ep, {}, &err);
  ASSERT_NE(tx, nullptr) << err;
  for (std::uint32_t id : {0x000U, 0x1A0U, 0x0A1U, 0x1A1U}) {
    fh::CanFrame f{};
    f.id = id;
    f.len = 1;
    ASSERT_TRUE(tx->send(f));
  }
  char line[512];
  for (std::uint32_t id : {0x1A0U, 0x1A1U}) {
    ASSERT_NE(std::fgets(line, sizeof line, p), nullptr);
    fh::CandumpRecord r;
    ASSERT_TRUE(fh::parse_candump_line(line, &r, &err)) << err << ": " << line;
    EXPECT_EQ(r.frame.id, id) << line;
  }
  EXPECT_EQ(exit_code(::pclose(p)), 0);
  std::remove(ready.c_str());
}
