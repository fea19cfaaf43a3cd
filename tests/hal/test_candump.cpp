// The candump -l / -L log format: our writer, and lines parsed back (ours and
// candump's).
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "fuelpump/hal/bus_options.hpp"
#include "fuelpump/hal/candump_log.hpp"
#include "fuelpump/protocol/protocol.hpp"

namespace fh = fuelpump::hal;
namespace fp = fuelpump::protocol;
using fh::CanFrame;

namespace {

constexpr std::int64_t kStamp = 1700000000123456789LL;  // ns; the log keeps microseconds

}  // namespace

TEST(Candump, ClassicLine) {
  CanFrame f;
  fp::encode(fp::FuelCommand{56.0F, 10.0F}, 3, f);
  EXPECT_EQ(fh::format_candump_line(f, kStamp, "vcan0"), "(1700000000.123456) vcan0 200#B203C0DA00640000");
}

TEST(Candump, FdLine) {
  fp::SensorFrame s{};
  s.frame_counter = 0x0A;
  CanFrame f;
  fp::encode(s, f);
  const std::string line = fh::format_candump_line(f, kStamp, "vcan0");
  EXPECT_EQ(line, "(1700000000.123456) vcan0 101##1" + std::string("0A") + std::string(94, '0'));
}

TEST(Candump, OtherShapes) {
  CanFrame e{};
  e.id = 0x1ABCDE01U | fh::kCanEffFlag;
  e.len = 3;
  e.data[0] = 0x01;
  e.data[1] = 0x02;
  e.data[2] = 0xFE;
  EXPECT_EQ(fh::format_candump_line(e, 5000, "can1"), "(0000000000.000005) can1 1ABCDE01#0102FE");
  CanFrame z{};
  z.id = 0x7;
  EXPECT_EQ(fh::format_candump_line(z, 0, "x"), "(0000000000.000000) x 007#");
  z.fd = true;
  EXPECT_EQ(fh::format_candump_line(z, 0, "x"), "(0000000000.000000) x 007##1");
}

// Every message of the protocol, written and parsed back.
TEST(Candump, EveryMessageParsesBack) {
  std::vector<CanFrame> frames;
  CanFrame f;
  fp::PwmCommand p{};
  p.duty[0] = 0.25F;
  p.enable = true;
  fp::encode(p, f);
  frames.push_back(f);
  fp::SensorFrame s{};
  s.time_ns = 123456789;
  fp::encode(s, f);
  frames.push_back(f);
  fp::encode(fp::FuelCommand{12.345F, 3.4F}, 14, f);
  frames.push_back(f);
  fp::encode(fp::DriveControl{}, 0, f);
  frames.push_back(f);
  fp::encode(fp::TelemetryFlow{1.0F, 2.0F, 3.0F}, f);
  frames.push_back(f);
  fp::encode(fp::TelemetryCurrents{1.0F, 2.0F, 3.0F, 4.0F}, f);
  frames.push_back(f);
  fp::encode(fp::TelemetryStatus{}, f);
  frames.push_back(f);
  std::int64_t t = kStamp;
  for (const CanFrame& in : frames) {
    const std::string line = fh::format_candump_line(in, t, "vcan0");
    fh::CandumpRecord r;
    std::string err;
    ASSERT_TRUE(fh::parse_candump_line(line + "\n", &r, &err)) << err;
    EXPECT_TRUE(fh::same_frame(in, r.frame)) << line;
    EXPECT_EQ(r.iface, "vcan0");
    EXPECT_EQ(r.stamp_ns, t / 1000 * 1000);
    EXPECT_EQ(r.fd_flags, in.fd ? 1 : 0);
    // and the format is a fixed point: parse -> write gives the same line
    EXPECT_EQ(fh::format_candump_line(r.frame, r.stamp_ns, r.iface), line);
    t += 50000;
  }
}

// What candump -L itself prints (kernels 6.0+ report CANFD_FDF too: flags 5).
TEST(Candump, ParsesCandumpOutput) {
  fh::CandumpRecord r;
  std::string err;
  ASSERT_TRUE(fh::parse_candump_line("(1699999999.999999) vcan0 456##5" + std::string(128, 'a'), &r, &err)) << err;
  EXPECT_TRUE(r.frame.fd);
  EXPECT_EQ(r.frame.len, 64);
  EXPECT_EQ(r.fd_flags, 5);
  EXPECT_EQ(r.frame.data[63], 0xAA);
  EXPECT_EQ(r.stamp_ns, 1699999999999999000LL);
  ASSERT_TRUE(fh::parse_candump_line("(1700000000.000001) can0 321#1122334455667788\r\n", &r, &err)) << err;
  EXPECT_FALSE(r.frame.fd);
  EXPECT_EQ(r.frame.id, 0x321U);
  EXPECT_EQ(r.frame.len, 8);
}

TEST(Candump, RejectsMalformedLines) {
  fh::CandumpRecord r;
  std::string err;
  const char* bad[] = {
      "",
      "1700000000.000000 vcan0 123#00",          // no parentheses
      "(1700000000.00000) vcan0 123#00",         // 5 fractional digits
      "(1700000000.000000)vcan0 123#00",         // no space
      "(1700000000.000000) vcan0",               // no frame
      "(1700000000.000000) vcan0 12#00",         // 2-digit id
      "(1700000000.000000) vcan0 800#00",        // 11-bit id too large
      "(1700000000.000000) vcan0 123#0",         // odd hex
      "(1700000000.000000) vcan0 123#001122334455667788",  // 9 classic bytes
      "(1700000000.000000) vcan0 123##1" "00112233445566778899",  // 10 FD bytes: no DLC
      "(1700000000.000000) vcan0 123##",         // no flags nibble
      "(1700000000.000000) vcan0 123#R",         // remote frame
      "(1700000000.000000) vcan0 12G#00",        // not hex
      "(1700000000.000000) vcan0 123#zz",
  };
  for (const char* line : bad) {
    EXPECT_FALSE(fh::parse_candump_line(line, &r, &err)) << line;
    EXPECT_FALSE(err.empty());
  }
}

// Seconds x 1e9 must fit the int64 nanoseconds: 12 digits used to overflow
// (undefined behaviour) instead of being an error.
TEST(Candump, TimeStampRange) {
  fh::CandumpRecord r;
  std::string err;
  for (const char* line : {"(9999999999.000000) vcan0 123#", "(999999999999.999999) vcan0 123#",
                           "(9223372036.854776) vcan0 123#", "(9223372037.000000) vcan0 123#"}) {
    EXPECT_FALSE(fh::parse_candump_line(line, &r, &err)) << line;
    EXPECT_NE(err.find("time stamp"), std::string::npos) << err;
  }
  // The largest that fits: INT64_MAX ns rounded down to the microsecond.
  ASSERT_TRUE(fh::parse_candump_line("(9223372036.854775) vcan0 123#", &r, &err)) << err;
  EXPECT_EQ(r.stamp_ns, 9223372036854775000LL);
  ASSERT_TRUE(fh::parse_candump_line("(0.000001) vcan0 123#", &r, &err)) << err;
  EXPECT_EQ(r.stamp_ns, 1000);
}

TEST(Candump, WriterCountsLinesAndStampsNow) {
  char* text = nullptr;
  std::size_t size = 0;
  std::FILE* mem = ::open_memstream(&text, &size);
  ASSERT_NE(mem, nullptr);
  {
    fh::CandumpWriter w(mem, "udp0");
    CanFrame f{};
    f.id = 0x300;
    f.len = 8;
    const std::int64_t before = fh::realtime_ns();
    ASSERT_TRUE(w.write(f, 0));  // 0: stamp with the current time
    ASSERT_TRUE(w.flush());
    EXPECT_EQ(w.lines(), 1U);
    fh::CandumpRecord r;
    std::string err;
    ASSERT_TRUE(fh::parse_candump_line(std::string(text, size), &r, &err)) << err;
    EXPECT_GE(r.stamp_ns, before / 1000 * 1000);
    EXPECT_EQ(r.iface, "udp0");
  }
  std::fclose(mem);
  std::free(text);
  std::string err;
  EXPECT_EQ(fh::CandumpWriter::open("/nonexistent-dir/x.log", "vcan0", &err), nullptr);
  EXPECT_NE(err.find("cannot open"), std::string::npos);
}
