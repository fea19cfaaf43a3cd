// The command lines of fuelpump-frame, fuelpump-fw and fuelpump-hil-report (house
// parser, hal/cli): a bad number or name is exit 2 at once, naming the option;
// good ones keep their meaning.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "fuelpump/protocol/codec.hpp"
#include "fuelpump/protocol/messages.hpp"

namespace pr = fuelpump::protocol;

namespace {

struct Result {
  int status = -1;
  std::string out;  // stdout and stderr
};

Result run(const std::string& exe, const std::string& args) {
  Result r;
  // timeout(1): a hang (as on /dev/zero) fails the test instead of stalling it.
  std::FILE* p = ::popen(("timeout 20 " + exe + " " + args + " 2>&1").c_str(), "r");
  if (p == nullptr) return r;
  char buf[4096];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int st = ::pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

// "ID#HEX" -> raw value of one FuelCommand signal.
std::uint64_t fuel_raw(const std::string& line, unsigned signal) {
  const std::size_t hash = line.find('#');
  std::uint8_t data[8] = {};
  for (std::size_t i = 0; i < 8 && hash + 2 + 2 * i < line.size(); ++i) {
    data[i] = static_cast<std::uint8_t>(std::stoul(line.substr(hash + 1 + 2 * i, 2), nullptr, 16));
  }
  const pr::SignalDef& s = pr::kFuelCommandDef.signals[signal];
  return pr::get_bits(data, s.start_bit, s.length);
}

void expect_usage_error(const std::string& exe, const std::string& args, const std::string& option) {
  const auto t0 = std::chrono::steady_clock::now();
  const Result r = run(exe, args);
  EXPECT_EQ(r.status, 2) << args << ": " << r.out;
  EXPECT_NE(r.out.find(option), std::string::npos) << args << ": the error names " << option << ": " << r.out;
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(10)) << args;
}

}  // namespace

// hal/protocol/README.md: raw = physical / factor, rounded half away from zero.
// 12.3455 / 0.001 = 12345.5 -> 12346 (the float32 of 12.3455 lies below the half).
TEST(FrameCli, RoundsTheDecimalAsTyped) {
  Result r = run(FUELPUMP_FRAME_EXE, "fuel --flow-lpm 12.3455 --counter 0");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(fuel_raw(r.out, pr::sig::kFuelFlowDemand), 12346U) << r.out;
  EXPECT_EQ(fuel_raw(r.out, pr::sig::kFuelHorizon), 20U) << "default 2 ms at 0.1 ms";
  r = run(FUELPUMP_FRAME_EXE, "fuel --flow-lpm 0.0005 --horizon-ms 2.05");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(fuel_raw(r.out, pr::sig::kFuelFlowDemand), 1U) << r.out;
  EXPECT_EQ(fuel_raw(r.out, pr::sig::kFuelHorizon), 21U) << r.out;
  r = run(FUELPUMP_FRAME_EXE, "fuel --flow-lpm 1.23454e1");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(fuel_raw(r.out, pr::sig::kFuelFlowDemand), 12345U) << r.out;
  r = run(FUELPUMP_FRAME_EXE, "fuel --flow-lpm 100");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(fuel_raw(r.out, pr::sig::kFuelFlowDemand), 100000U) << r.out;
}

TEST(FrameCli, GoodFramesAreTheCodecs) {
  pr::DriveControl d{};
  d.enable = true;
  d.controller = pr::Controller::kSmc;
  d.lockstep = true;
  fuelpump::hal::CanFrame f{};
  ASSERT_TRUE(pr::encode(d, 7, f));
  char want[64];
  int n = std::snprintf(want, sizeof want, "%03X#", static_cast<unsigned>(f.id));
  for (unsigned i = 0; i < f.len; ++i) n += std::snprintf(want + n, sizeof want - static_cast<std::size_t>(n), "%02X", f.data[i]);
  const Result r = run(FUELPUMP_FRAME_EXE, "control --enable 1 --controller smc --lockstep 1 --counter 7");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(r.out, std::string(want) + "\n");
}

TEST(FrameCli, BadValuesAreUsageErrors) {
  expect_usage_error(FUELPUMP_FRAME_EXE, "fuel --flow-lpm 1 --counter 3.7", "--counter");
  expect_usage_error(FUELPUMP_FRAME_EXE, "fuel --flow-lpm 1 --counter 15", "--counter");
  expect_usage_error(FUELPUMP_FRAME_EXE, "fuel --flow-lpm 1abc", "--flow-lpm");
  expect_usage_error(FUELPUMP_FRAME_EXE, "fuel --flow-lpm 100.0005", "--flow-lpm");
  expect_usage_error(FUELPUMP_FRAME_EXE, "fuel --flow-lpm -0.0005", "--flow-lpm");
  expect_usage_error(FUELPUMP_FRAME_EXE, "fuel --flow-lpm nan", "--flow-lpm");
  expect_usage_error(FUELPUMP_FRAME_EXE, "fuel --flow-lpm 1 --horizon-ms 100.05", "--horizon-ms");
  expect_usage_error(FUELPUMP_FRAME_EXE, "control --enable 2", "--enable");
  expect_usage_error(FUELPUMP_FRAME_EXE, "control --controller lqr", "--controller");
}

// --max-steps -1 used to wrap to 2^64-1 and abort in vector::reserve.
TEST(FwCli, BadNumbersAreUsageErrors) {
  expect_usage_error(FUELPUMP_FW_EXE, "--bus udp:127.0.0.1:0 --max-steps -1", "--max-steps");
  expect_usage_error(FUELPUMP_FW_EXE, "--bus udp:127.0.0.1:0 --max-steps 0", "--max-steps");
  expect_usage_error(FUELPUMP_FW_EXE, "--bus udp:127.0.0.1:0 --max-steps 99999999999999999999", "--max-steps");
  expect_usage_error(FUELPUMP_FW_EXE, "--bus udp:127.0.0.1:0 --cpu 1abc", "--cpu");
  expect_usage_error(FUELPUMP_FW_EXE, "--bus udp:127.0.0.1:0 --priority 100", "--priority");
  expect_usage_error(FUELPUMP_FW_EXE, "--max-steps 10", "--bus");
  expect_usage_error(FUELPUMP_FW_EXE, "--bus udp:127.0.0.1:0 --frobnicate", "--frobnicate");
}

class HilReportCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = ::testing::TempDir();
    plant_ = dir_ + "hil_report_cli_plant_" + std::to_string(::getpid()) + ".csv";
    fw_ = dir_ + "hil_report_cli_fw_" + std::to_string(::getpid()) + ".csv";
    std::ofstream(plant_) << "k,t_s,flowmeter_m3_s,flow_m3_s,omega_rad_s,id_A,iq_A,ix_A,iy_A,Po_Pa,TL_Nm,Te_Nm\n"
                          << "0,0,0,0,0,0,0,0,0,0,0,0\n"
                          << "1abc,0,0,0,0,0,0,0,0,0,0,0\n";
    std::ofstream(fw_) << "sensor_counter,omega_est_rad_s,omega_ref_rad_s,id_ref_A,ud_V,uq_V,u_demand_V,u_limit_V,"
                          "voltage_limited,ym_omega_rad_s,s2,eps2,gam2,d_a1,d_b1,d_c1,d_a2,d_b2,d_c2\n";
  }
  void TearDown() override {
    std::remove(plant_.c_str());
    std::remove(fw_.c_str());
  }
  std::string logs() const { return " --plant-log " + plant_ + " --fw-log " + fw_; }
  std::string dir_, plant_, fw_;
};

TEST_F(HilReportCli, BadNamesAndNumbersAreUsageErrors) {
  expect_usage_error(FUELPUMP_HIL_REPORT_EXE, "--case 4" + logs(), "--case");
  expect_usage_error(FUELPUMP_HIL_REPORT_EXE, "--case 3 --mode fast" + logs(), "--mode");
  expect_usage_error(FUELPUMP_HIL_REPORT_EXE, "--case 3 --controller lqr" + logs(), "--controller");
  expect_usage_error(FUELPUMP_HIL_REPORT_EXE, "--case 3 --preview-ms 1abc" + logs(), "--preview-ms");
  expect_usage_error(FUELPUMP_HIL_REPORT_EXE, "--case 3 --preview-ms nan" + logs(), "--preview-ms");
}

// /dev/zero has no newline: the line reader used to grow one line forever.
TEST_F(HilReportCli, InputThatIsNotARegularFileIsAnError) {
  expect_usage_error(FUELPUMP_HIL_REPORT_EXE, "--case 3 --plant-log /dev/zero --fw-log " + fw_, "--plant-log");
  expect_usage_error(FUELPUMP_HIL_REPORT_EXE, "--case 3 --plant-log " + plant_ + " --fw-log " + dir_, "--fw-log");
  expect_usage_error(FUELPUMP_HIL_REPORT_EXE, "--scenario /dev/zero" + logs(), "--scenario");
  expect_usage_error(FUELPUMP_HIL_REPORT_EXE, "--case 3 --plant-log " + dir_ + "no_such_file --fw-log " + fw_,
                     "--plant-log");
}

// A cell is a number only if all of it is: "1abc" used to read as 1.
TEST_F(HilReportCli, CellWithTrailingGarbageNamesTheLine) {
  const Result r = run(FUELPUMP_HIL_REPORT_EXE, "--case 3" + logs());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find(plant_ + ":3:"), std::string::npos) << r.out;
}

namespace {
std::uint16_t free_udp_port() {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof sa;
  std::uint16_t port = 0;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&sa), sizeof sa) == 0 &&
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&sa), &len) == 0) {
    port = ntohs(sa.sin_port);
  }
  ::close(fd);
  return port;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
}  // namespace

// Datagrams that are not frames are dropped by the UDP transport; the firmware's
// exit summary says how many and why.
TEST(FwCli, ExitSummaryReportsDroppedDatagramsPerReason) {
  const std::uint16_t port = free_udp_port();
  ASSERT_NE(port, 0);
  const std::string err_file = ::testing::TempDir() + "fw_cli_drops_" + std::to_string(::getpid()) + ".txt";
  std::remove(err_file.c_str());
  const std::string cmd = std::string(FUELPUMP_FW_EXE) + " --bus udp:127.0.0.1:" + std::to_string(port) + ":" +
                          std::to_string(port + 1 == 65536 ? 1 : port + 1) + " --max-steps 100 2>" + err_file +
                          " & echo $!";
  std::FILE* p = ::popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  char buf[64] = {};
  ASSERT_NE(std::fgets(buf, sizeof buf, p), nullptr);
  ::pclose(p);
  const pid_t pid = static_cast<pid_t>(std::stol(buf));
  for (int i = 0; i < 200 && slurp(err_file).find("waiting") == std::string::npos; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  to.sin_port = htons(port);
  const char junk[5] = {'h', 'e', 'l', 'l', 'o'};
  for (int i = 0; i < 3; ++i) {
    ASSERT_EQ(::sendto(fd, junk, sizeof junk, 0, reinterpret_cast<sockaddr*>(&to), sizeof to), 5);
  }
  ::close(fd);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the firmware polls every 1 ms
  ::kill(pid, SIGTERM);
  std::string err;
  for (int i = 0; i < 300 && (err = slurp(err_file)).find("filtered") == std::string::npos; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_NE(err.find("dropped 3 (wrong_size 3)"), std::string::npos) << err;
  std::remove(err_file.c_str());
}
