// The UDP transport: datagram layout, two buses in one process, across a fork,
// 10^4 frames in order with none lost, filters, malformed datagrams, timeouts.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "fuelpump/hal/bus_factory.hpp"
#include "fuelpump/hal/candump_log.hpp"
#include "fuelpump/hal/udp_bus.hpp"
#include "fuelpump/protocol/protocol.hpp"

namespace fh = fuelpump::hal;
namespace fp = fuelpump::protocol;
using fh::CanFrame;

namespace {

constexpr int kWaitUs = 2000000;  // generous: never hit unless something is broken

std::unique_ptr<fh::UdpBus> open_udp(const fh::BusOptions& opt = {}) {
  fh::UdpEndpoint ep;
  ep.port = 0;
  std::string err;
  auto b = fh::UdpBus::open(ep, opt, &err);
  EXPECT_NE(b, nullptr) << err;
  return b;
}

// Two buses that send to each other.
struct Pair {
  std::unique_ptr<fh::UdpBus> a, b;
  Pair(const fh::BusOptions& oa = {}, const fh::BusOptions& ob = {}) : a(open_udp(oa)), b(open_udp(ob)) {
    EXPECT_TRUE(a->add_peer(b->local_port()));
    EXPECT_TRUE(b->add_peer(a->local_port()));
  }
};

CanFrame numbered(std::uint32_t i) {
  fp::PwmCommand p{};
  p.frame_counter = i;
  p.sensor_counter = i ^ 0xA5A5A5A5U;
  for (int k = 0; k < 6; ++k) p.duty[k] = static_cast<float>(i % 1000U) * 0.001F + static_cast<float>(k);
  p.enable = (i & 1U) != 0U;
  CanFrame f;
  fp::encode(p, f);
  return f;
}

std::vector<CanFrame> one_of_each() {
  std::vector<CanFrame> v;
  CanFrame f;
  fp::PwmCommand p{};
  p.frame_counter = 1;
  p.duty[2] = 0.5F;
  fp::encode(p, f);
  v.push_back(f);
  fp::SensorFrame s{};
  s.time_ns = 50000;
  s.vdc_V = 270.0F;
  fp::encode(s, f);
  v.push_back(f);
  fp::encode(fp::FuelCommand{56.0F, 10.0F}, 3, f);
  v.push_back(f);
  fp::DriveControl c{};
  c.enable = true;
  fp::encode(c, 1, f);
  v.push_back(f);
  fp::encode(fp::TelemetryFlow{55.0F, 6000.0F, 56.0F}, f);
  v.push_back(f);
  fp::encode(fp::TelemetryCurrents{0.5F, 22.0F, 0.1F, -0.1F}, f);
  v.push_back(f);
  fp::encode(fp::TelemetryStatus{}, f);
  v.push_back(f);
  CanFrame ext{};
  ext.id = 0x1ABCDE01U | fh::kCanEffFlag;
  ext.len = 3;
  ext.data[0] = 1;
  ext.data[1] = 2;
  ext.data[2] = 3;
  v.push_back(ext);
  CanFrame fd64{};
  fd64.id = 0x456;
  fd64.fd = true;
  fd64.len = 64;
  for (int i = 0; i < 64; ++i) fd64.data[i] = static_cast<std::uint8_t>(i * 3 + 1);
  v.push_back(fd64);
  return v;
}

// Sends raw bytes to a port from a plain UDP socket.
void inject(std::uint16_t port, const void* data, std::size_t n) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_port = htons(port);
  sa.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::sendto(fd, data, n, 0, reinterpret_cast<sockaddr*>(&sa), sizeof sa), static_cast<ssize_t>(n));
  ::close(fd);
}

}  // namespace

TEST(UdpDatagram, IsTheLinuxCanfdFrameLayout) {
  CanFrame f{};
  f.id = 0x101;
  f.fd = true;
  f.len = 48;
  for (int i = 0; i < 48; ++i) f.data[i] = static_cast<std::uint8_t>(0xA0 + i);
  std::uint8_t d[fh::kUdpDatagramSize];
  fh::to_datagram(f, d);
  EXPECT_EQ(d[0], 0x01);
  EXPECT_EQ(d[1], 0x01);
  EXPECT_EQ(d[2], 0x00);
  EXPECT_EQ(d[3], 0x00);
  EXPECT_EQ(d[4], 48);
  EXPECT_EQ(d[5], 0x05) << "CANFD_FDF | CANFD_BRS";
  EXPECT_EQ(d[6], 0);
  EXPECT_EQ(d[7], 0);
  EXPECT_EQ(d[8], 0xA0);
  EXPECT_EQ(d[8 + 47], 0xA0 + 47);
  for (std::size_t i = 8 + 48; i < fh::kUdpDatagramSize; ++i) EXPECT_EQ(d[i], 0);
  CanFrame back;
  ASSERT_TRUE(fh::from_datagram(d, sizeof d, &back));
  EXPECT_TRUE(fh::same_frame(f, back));

  CanFrame c{};
  c.id = 0x12345678U | fh::kCanEffFlag;
  c.len = 2;
  c.data[0] = 0xBE;
  c.data[1] = 0xEF;
  fh::to_datagram(c, d);
  EXPECT_EQ(d[0], 0x78);
  EXPECT_EQ(d[3], 0x92) << "bit 31 = CAN_EFF_FLAG";
  EXPECT_EQ(d[5], 0x00) << "classic: no flags";
  ASSERT_TRUE(fh::from_datagram(d, sizeof d, &back));
  EXPECT_TRUE(fh::same_frame(c, back));
}

TEST(UdpDatagram, RejectsMalformed) {
  CanFrame f = numbered(1);
  std::uint8_t good[fh::kUdpDatagramSize];
  fh::to_datagram(f, good);
  CanFrame out;
  ASSERT_TRUE(fh::from_datagram(good, sizeof good, &out));
  EXPECT_FALSE(fh::from_datagram(good, 71, &out));
  EXPECT_FALSE(fh::from_datagram(good, 16, &out)) << "no 16-byte can_frame variant";
  auto mutate = [&](std::size_t i, std::uint8_t v) {
    std::uint8_t d[fh::kUdpDatagramSize];
    std::memcpy(d, good, sizeof d);
    d[i] = v;
    return fh::from_datagram(d, sizeof d, &out);
  };
  EXPECT_FALSE(mutate(4, 49)) << "49 is not an FD length";
  EXPECT_FALSE(mutate(4, 65));
  EXPECT_FALSE(mutate(5, 0x05 | 0x08)) << "unknown flag";
  EXPECT_TRUE(mutate(5, 0x04)) << "FDF without BRS is still FD";
  EXPECT_TRUE(mutate(5, 0x06)) << "ESI allowed";
  EXPECT_FALSE(mutate(6, 1));
  EXPECT_FALSE(mutate(7, 1));
  EXPECT_FALSE(mutate(71, 1)) << "bytes beyond len must be 0";
  EXPECT_FALSE(mutate(3, 0x40)) << "RTR flag";
  EXPECT_FALSE(mutate(3, 0x20)) << "error flag";
  EXPECT_FALSE(mutate(1, 0x08)) << "11-bit id above 0x7FF";
  // classic with flags or more than 8 bytes
  CanFrame c{};
  c.id = 0x200;
  c.len = 8;
  std::uint8_t d[fh::kUdpDatagramSize];
  fh::to_datagram(c, d);
  d[5] = 0x01;
  EXPECT_FALSE(fh::from_datagram(d, sizeof d, &out)) << "BRS without FDF";
  d[5] = 0;
  d[4] = 9;
  EXPECT_FALSE(fh::from_datagram(d, sizeof d, &out));
}

TEST(UdpBus, EveryMessageEndToEnd) {
  Pair p;
  const std::vector<CanFrame> frames = one_of_each();
  for (const CanFrame& f : frames) ASSERT_TRUE(p.a->send(f)) << p.a->last_error();
  std::vector<CanFrame> got(frames.size() + 1);
  std::vector<std::int64_t> stamps(got.size());
  std::size_t n = 0;
  while (n < frames.size()) {
    const int k = p.b->receive(got.data() + n, static_cast<int>(got.size() - n), kWaitUs, stamps.data() + n);
    ASSERT_GT(k, 0) << p.b->last_error();
    n += static_cast<std::size_t>(k);
  }
  const std::int64_t now = fh::realtime_ns();
  for (std::size_t i = 0; i < frames.size(); ++i) {
    EXPECT_TRUE(fh::same_frame(frames[i], got[i])) << i;
    EXPECT_GT(stamps[i], now - 10'000'000'000LL) << "SO_TIMESTAMP wall-clock stamp";
    EXPECT_LE(stamps[i], now);
  }
  // The protocol decodes on the far side.
  fp::CommandReceiver rx;
  EXPECT_EQ(rx.process(got[2], 0).status, fp::RxStatus::kOk);
  EXPECT_EQ(rx.process(got[3], 0).status, fp::RxStatus::kOk);
  // Nothing more, and the sender never gets its own frames back.
  EXPECT_EQ(p.b->receive(got.data(), 1, 20000), 0);
  EXPECT_EQ(p.a->receive(got.data(), 1, 20000), 0);
  EXPECT_EQ(p.a->stats().tx_frames, frames.size());
  EXPECT_EQ(p.b->stats().rx_frames, frames.size());
}

// 10^4 frames from one bus to another in one process: in order, none lost. Sent in
// bursts of 64 (well inside the socket buffer), each burst drained before the next.
TEST(UdpBus, TenThousandFramesInOrderInOneProcess) {
  Pair p;
  constexpr std::uint32_t kFrames = 10000;
  constexpr std::uint32_t kBurst = 64;
  fp::SequenceTracker seq;
  CanFrame buf[kBurst];
  std::uint32_t sent = 0, received = 0;
  while (sent < kFrames) {
    const std::uint32_t burst = kFrames - sent < kBurst ? kFrames - sent : kBurst;
    for (std::uint32_t i = 0; i < burst; ++i) ASSERT_TRUE(p.a->send(numbered(sent++)));
    std::uint32_t got = 0;
    while (got < burst) {
      const int k = p.b->receive(buf, static_cast<int>(kBurst), kWaitUs);
      ASSERT_GT(k, 0) << "lost after " << received;
      for (int i = 0; i < k; ++i) {
        fp::PwmCommand m{};
        ASSERT_EQ(fp::decode(buf[i], m), fp::RxStatus::kOk);
        ASSERT_TRUE(fh::same_frame(buf[i], numbered(received)));
        const fp::SeqEvent e = seq.observe(m.frame_counter);
        ASSERT_TRUE(e == fp::SeqEvent::kFirst || e == fp::SeqEvent::kNext);
        ++received;
      }
      got += static_cast<std::uint32_t>(k);
    }
  }
  EXPECT_EQ(received, kFrames);
  EXPECT_EQ(seq.missed(), 0U);
  EXPECT_EQ(p.b->stats().rx_dropped, 0U);
}

// Two processes in lockstep, as firmware and plant run: the child plays the plant
// (sends SensorFrame n, waits for the PwmCommand answering n), the parent the
// firmware. 10^4 periods, every counter checked on both sides.
TEST(UdpBus, TenThousandLockstepPeriodsAcrossFork) {
  Pair p;
  constexpr std::uint32_t kPeriods = 10000;
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    // child: the plant, on bus b
    p.a.reset();
    int rc = 0;
    fp::SequenceTracker seq;
    for (std::uint32_t n = 0; n < kPeriods && rc == 0; ++n) {
      fp::SensorFrame s{};
      s.frame_counter = n;
      s.time_ns = static_cast<std::uint64_t>(n) * 50000U;
      s.vdc_V = 270.0F;
      s.theta_m_rad = static_cast<float>(n % 628U) * 0.01F;
      CanFrame f;
      fp::encode(s, f);
      if (!p.b->send(f)) rc = 2;
      CanFrame in;
      if (rc == 0 && p.b->receive(&in, 1, kWaitUs) != 1) rc = 3;
      fp::PwmCommand cmd{};
      if (rc == 0 && fp::decode(in, cmd) != fp::RxStatus::kOk) rc = 4;
      if (rc == 0 && cmd.sensor_counter != n) rc = 5;
      if (rc == 0 && seq.observe(cmd.frame_counter) != (n == 0 ? fp::SeqEvent::kFirst : fp::SeqEvent::kNext)) rc = 6;
      if (rc == 0 && cmd.duty[0] != s.theta_m_rad * 0.5F) rc = 7;  // the "firmware" answer
    }
    ::_exit(rc);
  }
  // parent: the firmware, on bus a
  p.b.reset();
  fp::SequenceTracker seq;
  std::uint32_t n = 0;
  for (; n < kPeriods; ++n) {
    CanFrame in;
    if (p.a->receive(&in, 1, kWaitUs) != 1) break;
    fp::SensorFrame s{};
    if (fp::decode(in, s) != fp::RxStatus::kOk) break;
    const fp::SeqEvent e = seq.observe(s.frame_counter);
    if (e != (n == 0 ? fp::SeqEvent::kFirst : fp::SeqEvent::kNext) || s.frame_counter != n) break;
    fp::PwmCommand cmd{};
    cmd.frame_counter = 1000000U + n;
    cmd.sensor_counter = s.frame_counter;
    cmd.duty[0] = s.theta_m_rad * 0.5F;
    cmd.enable = true;
    CanFrame out;
    fp::encode(cmd, out);
    if (!p.a->send(out)) break;
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  EXPECT_EQ(n, kPeriods) << "parent stopped early";
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "child (plant) check failed";
  EXPECT_EQ(seq.missed(), 0U);
}

TEST(UdpBus, ThreeProcessesWorthOfBusesOnePeerList) {
  auto a = open_udp(), b = open_udp(), c = open_udp();
  ASSERT_TRUE(a->add_peer(b->local_port()));
  ASSERT_TRUE(a->add_peer(c->local_port()));
  const CanFrame f = numbered(7);
  ASSERT_TRUE(a->send(f));
  CanFrame got;
  ASSERT_EQ(b->receive(&got, 1, kWaitUs), 1);
  EXPECT_TRUE(fh::same_frame(f, got));
  ASSERT_EQ(c->receive(&got, 1, kWaitUs), 1);
  EXPECT_TRUE(fh::same_frame(f, got));
  EXPECT_NE(std::string(a->name()).find(std::to_string(b->local_port()) + "," + std::to_string(c->local_port())),
            std::string::npos)
      << a->name();
}

TEST(UdpBus, ReceiveFilterInUserSpace) {
  fh::BusOptions only;
  only.rx_ids = {fp::kIdSensorFrame, fp::kIdFuelCommand};
  Pair p({}, only);
  for (const CanFrame& f : one_of_each()) ASSERT_TRUE(p.a->send(f));
  CanFrame got[16];
  int n = 0;
  for (int tries = 0; tries < 2; ++tries) n += p.b->receive(got + n, 16 - n, 100000);
  ASSERT_EQ(n, 2);
  EXPECT_EQ(got[0].id, fp::kIdSensorFrame);
  EXPECT_EQ(got[1].id, fp::kIdFuelCommand);
  EXPECT_EQ(p.b->stats().rx_filtered, 7U);
}

TEST(UdpBus, MalformedDatagramsAreDroppedAndCounted) {
  Pair p;
  const std::uint8_t junk[10] = {1, 2, 3};
  inject(p.b->local_port(), junk, sizeof junk);
  std::uint8_t big[100] = {};
  inject(p.b->local_port(), big, sizeof big);
  std::uint8_t bad[fh::kUdpDatagramSize] = {};
  bad[4] = 9;  // classic with 9 bytes
  inject(p.b->local_port(), bad, sizeof bad);
  std::uint8_t good[fh::kUdpDatagramSize];
  fh::to_datagram(numbered(5), good);
  inject(p.b->local_port(), good, sizeof good);  // from a foreign socket: accepted
  CanFrame got;
  ASSERT_EQ(p.b->receive(&got, 1, kWaitUs), 1);
  EXPECT_TRUE(fh::same_frame(got, numbered(5)));
  EXPECT_EQ(p.b->stats().rx_dropped, 3U);
}

// Random datagrams (a port scan, another program) are counted per reason, so a
// program's exit summary can say what arrived besides our frames.
TEST(UdpBus, DropsAreCountedPerReason) {
  Pair p;
  const std::uint8_t junk[10] = {1, 2, 3};
  inject(p.b->local_port(), junk, sizeof junk);  // short
  std::uint8_t big[100] = {};
  inject(p.b->local_port(), big, sizeof big);  // long (truncated)
  std::uint8_t flags[fh::kUdpDatagramSize] = {};
  flags[5] = 0x80;  // unknown kind flag
  inject(p.b->local_port(), flags, sizeof flags);
  std::uint8_t reserved[fh::kUdpDatagramSize] = {};
  reserved[7] = 1;
  inject(p.b->local_port(), reserved, sizeof reserved);
  std::uint8_t bad_len[fh::kUdpDatagramSize] = {};
  bad_len[4] = 9;  // classic with 9 bytes
  inject(p.b->local_port(), bad_len, sizeof bad_len);
  std::uint8_t padding[fh::kUdpDatagramSize] = {};
  padding[4] = 1;
  padding[20] = 0xAA;  // beyond the one data byte
  inject(p.b->local_port(), padding, sizeof padding);
  std::uint8_t good[fh::kUdpDatagramSize];
  fh::to_datagram(numbered(5), good);
  inject(p.b->local_port(), good, sizeof good);
  CanFrame got;
  ASSERT_EQ(p.b->receive(&got, 1, kWaitUs), 1);
  const fh::BusStats st = p.b->stats();
  EXPECT_EQ(st.rx_dropped, 6U);
  EXPECT_EQ(st.dropped(fh::RxDropReason::kWrongSize), 2U);
  EXPECT_EQ(st.dropped(fh::RxDropReason::kBadFlags), 1U);
  EXPECT_EQ(st.dropped(fh::RxDropReason::kReservedSet), 1U);
  EXPECT_EQ(st.dropped(fh::RxDropReason::kMalformedFrame), 1U);
  EXPECT_EQ(st.dropped(fh::RxDropReason::kPaddingSet), 1U);
  const std::string line = fh::bus_stats_line(*p.b);
  EXPECT_NE(line.find("dropped 6 (wrong_size 2 bad_flags 1 reserved_set 1 malformed_frame 1 padding_set 1)"),
            std::string::npos)
      << line;
  EXPECT_NE(line.find("rx 1 frames"), std::string::npos) << line;
}

TEST(UdpBus, BatchesAndTimeouts) {
  Pair p;
  for (std::uint32_t i = 0; i < 10; ++i) ASSERT_TRUE(p.a->send(numbered(i)));
  CanFrame got[4];
  std::uint32_t next = 0;
  int total = 0;
  while (total < 10) {
    const int k = p.b->receive(got, 4, kWaitUs);
    ASSERT_GT(k, 0);
    ASSERT_LE(k, 4);
    for (int i = 0; i < k; ++i) EXPECT_TRUE(fh::same_frame(got[i], numbered(next++)));
    total += k;
  }
  EXPECT_EQ(p.b->receive(got, 4, 0), 0) << "timeout 0: poll only";
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(p.b->receive(got, 4, 30000), 0);
  const auto waited = std::chrono::steady_clock::now() - t0;
  EXPECT_GE(waited, std::chrono::microseconds(29000));
  EXPECT_LT(waited, std::chrono::seconds(2));
  EXPECT_EQ(p.b->receive(got, 0, 1000), 0);
}

// filter_in_kernel: the same identifiers pass (a 29-bit one too), the others never
// reach user space (not counted as filtered), and a datagram that is not one frame
// long still reaches user space and is dropped and counted by reason.
TEST(UdpBus, ReceiveFilterInTheKernel) {
  fh::BusOptions only;
  only.rx_ids = {fp::kIdSensorFrame, fp::kIdFuelCommand, 0x1ABCDE01U | fh::kCanEffFlag};
  only.filter_in_kernel = true;
  Pair p({}, only);
  for (const CanFrame& f : one_of_each()) ASSERT_TRUE(p.a->send(f));
  const std::uint8_t junk[10] = {1, 2, 3};
  inject(p.b->local_port(), junk, sizeof junk);
  CanFrame got[16];
  int n = 0;
  for (int tries = 0; tries < 3 && n < 3; ++tries) n += p.b->receive(got + n, 16 - n, 100000);
  ASSERT_EQ(n, 3);
  EXPECT_EQ(got[0].id, fp::kIdSensorFrame);
  EXPECT_EQ(got[1].id, fp::kIdFuelCommand);
  EXPECT_EQ(got[2].id, 0x1ABCDE01U | fh::kCanEffFlag);
  EXPECT_EQ(p.b->receive(got, 16, 20000), 0) << "a frame outside the filter reached user space";
  EXPECT_EQ(p.b->stats().rx_filtered, 0U) << "the kernel dropped them: nothing to filter in user space";
  EXPECT_EQ(p.b->stats().dropped(fh::RxDropReason::kWrongSize), 1U);
}

// The kernel subsample (BusOptions::subsample_*): SensorFrames pass only when their
// FrameCounter % 10 is 0 or 1, whatever the counter's high bytes; the other identifiers
// in rx_ids pass untouched (PwmCommand numbered the same way), those outside none.
TEST(UdpBus, KernelSubsampleOfACounter) {
  fh::BusOptions opt;
  opt.rx_ids = {fp::kIdSensorFrame, fp::kIdPwmCommand};
  opt.filter_in_kernel = true;
  opt.subsample_id = fp::kIdSensorFrame;
  opt.subsample_modulus = 10;
  opt.subsample_first = 2;
  Pair p({}, opt);
  const std::uint32_t counters[] = {0, 1, 2, 5, 9, 10, 11, 19, 20, 21, 0x01020309U, 0x0102030AU, 0xFFFFFFFFU,
                                    4294967290U, 4294967291U};
  std::vector<std::uint32_t> expected;
  for (const std::uint32_t k : counters) {
    fp::SensorFrame sf{};
    sf.frame_counter = k;
    sf.time_ns = k;
    CanFrame f;
    fp::encode(sf, f);
    ASSERT_TRUE(p.a->send(f));
    if (k % 10U < 2U) expected.push_back(k);
  }
  ASSERT_TRUE(p.a->send(numbered(7)));  // another identifier of rx_ids: not subsampled
  CanFrame other{};
  other.id = fp::kIdFuelCommand;  // outside rx_ids
  other.len = 8;
  ASSERT_TRUE(p.a->send(other));
  CanFrame got[32];
  int n = 0;
  const int want = static_cast<int>(expected.size()) + 1;
  for (int tries = 0; tries < 5 && n < want; ++tries) n += p.b->receive(got + n, 32 - n, 100000);
  ASSERT_EQ(n, want);
  for (std::size_t i = 0; i < expected.size(); ++i) {
    fp::SensorFrame sf{};
    ASSERT_EQ(got[i].id, fp::kIdSensorFrame);
    ASSERT_EQ(fp::decode(got[i], sf), fp::RxStatus::kOk);
    EXPECT_EQ(sf.frame_counter, expected[i]) << i;
  }
  EXPECT_TRUE(fh::same_frame(got[expected.size()], numbered(7)));
  EXPECT_EQ(p.b->receive(got, 32, 20000), 0) << "a frame outside the filter or the subsample reached user space";
}

// A subsample of an identifier the bus does not receive, or of none of each modulus, is refused.
TEST(UdpBus, KernelSubsampleOutsideTheIdentifiersIsRefused) {
  fh::BusOptions opt;
  opt.rx_ids = {fp::kIdPwmCommand};
  opt.filter_in_kernel = true;
  opt.subsample_id = fp::kIdSensorFrame;
  opt.subsample_modulus = 10;
  opt.subsample_first = 2;
  std::string err;
  EXPECT_EQ(fh::UdpBus::open(fh::UdpEndpoint{}, opt, &err), nullptr);
  EXPECT_NE(err.find("subsample"), std::string::npos) << err;
  opt.rx_ids.push_back(fp::kIdSensorFrame);
  opt.subsample_first = 0;
  err.clear();
  EXPECT_EQ(fh::UdpBus::open(fh::UdpEndpoint{}, opt, &err), nullptr);
  EXPECT_NE(err.find("subsample"), std::string::npos) << err;
}

TEST(UdpBus, KernelFilterOfTooManyIdentifiersIsRefused) {
  fh::BusOptions many;
  for (std::uint32_t i = 0; i < 300; ++i) many.rx_ids.push_back(i);
  many.filter_in_kernel = true;
  std::string err;
  EXPECT_EQ(fh::UdpBus::open(fh::UdpEndpoint{}, many, &err), nullptr);
  EXPECT_NE(err.find("at most"), std::string::npos) << err;
}

// One send() reaches every peer (one sendmmsg), in order, for several frames.
TEST(UdpBus, OneSendReachesEveryPeer) {
  auto tx = open_udp();
  std::unique_ptr<fh::UdpBus> rx[3] = {open_udp(), open_udp(), open_udp()};
  for (auto& r : rx) ASSERT_TRUE(tx->add_peer(r->local_port()));
  for (std::uint32_t i = 0; i < 5; ++i) ASSERT_TRUE(tx->send(numbered(i)));
  for (auto& r : rx) {
    CanFrame got[8];
    int n = 0;
    for (int tries = 0; tries < 5 && n < 5; ++tries) n += r->receive(got + n, 8 - n, kWaitUs);
    ASSERT_EQ(n, 5) << r->name();
    for (std::uint32_t i = 0; i < 5; ++i) EXPECT_TRUE(fh::same_frame(got[i], numbered(i))) << r->name() << " " << i;
  }
  EXPECT_EQ(tx->stats().tx_frames, 5U);
  EXPECT_EQ(tx->stats().tx_errors, 0U);
}

// After a read that emptied the queue, receive() sleeps first: it still gets a
// frame that is already waiting, and it still times out when none comes.
TEST(UdpBus, ReceiveAfterAnEmptiedQueue) {
  Pair p;
  CanFrame got[4];
  ASSERT_TRUE(p.a->send(numbered(1)));
  ASSERT_EQ(p.b->receive(got, 4, kWaitUs), 1);  // emptied
  ASSERT_TRUE(p.a->send(numbered(2)));
  ASSERT_TRUE(p.a->send(numbered(3)));
  int n = 0;
  for (int tries = 0; tries < 3 && n < 2; ++tries) n += p.b->receive(got + n, 4 - n, kWaitUs);
  ASSERT_EQ(n, 2);
  EXPECT_TRUE(fh::same_frame(got[0], numbered(2)));
  EXPECT_TRUE(fh::same_frame(got[1], numbered(3)));
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(p.b->receive(got, 4, 30000), 0);
  EXPECT_GE(std::chrono::steady_clock::now() - t0, std::chrono::microseconds(29000));
  EXPECT_EQ(p.b->receive(got, 4, 0), 0) << "timeout 0: poll only";
}

// A frame the filter drops is not an answer: receive() goes on waiting for one
// until its timeout, also now that one recvmmsg reads a whole batch.
TEST(UdpBus, FilteredFrameDoesNotEndTheWait) {
  fh::BusOptions only;
  only.rx_ids = {fp::kIdSensorFrame};
  Pair p({}, only);
  ASSERT_TRUE(p.a->send(numbered(1)));  // a PwmCommand: filtered
  CanFrame got[4];
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(p.b->receive(got, 4, 30000), 0);
  EXPECT_GE(std::chrono::steady_clock::now() - t0, std::chrono::microseconds(29000));
  EXPECT_EQ(p.b->stats().rx_filtered, 1U);
}

// spin_us: receive() spins on non-blocking reads before it sleeps; it still gets
// the frame that arrives while it spins, a frame after the spin (asleep by then),
// and it still ends at its timeout.
TEST(UdpBus, SpinningReceiveGetsFramesAndKeepsItsTimeout) {
  fh::UdpEndpoint ep;
  ep.spin_us = 2000;
  std::string err;
  std::unique_ptr<fh::UdpBus> spinner = fh::UdpBus::open(ep, {}, &err);
  ASSERT_NE(spinner, nullptr) << err;
  std::unique_ptr<fh::UdpBus> peer = open_udp();
  ASSERT_TRUE(peer->add_peer(spinner->local_port()));
  CanFrame got[4];
  for (const int delay_us : {500, 20000}) {  // within the spin, then after it
    std::fflush(nullptr);
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      ::usleep(static_cast<useconds_t>(delay_us));
      ::_exit(peer->send(numbered(static_cast<std::uint32_t>(delay_us))) ? 0 : 1);
    }
    ASSERT_EQ(spinner->receive(got, 4, kWaitUs), 1) << "delay " << delay_us << " us";
    EXPECT_TRUE(fh::same_frame(got[0], numbered(static_cast<std::uint32_t>(delay_us))));
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  }
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(spinner->receive(got, 4, 30000), 0);
  const auto waited = std::chrono::steady_clock::now() - t0;
  EXPECT_GE(waited, std::chrono::microseconds(29000));
  // the spin (2 ms) is inside the 30 ms, not added to it nor stretched; 150 ms
  // leaves room for a loaded host's late wake-up
  EXPECT_LT(waited, std::chrono::milliseconds(150));
  EXPECT_EQ(spinner->receive(got, 4, 0), 0) << "timeout 0: one poll, no spin";
}

TEST(UdpBus, SendErrorsAreClear) {
  auto lonely = open_udp();
  EXPECT_FALSE(lonely->send(numbered(1)));
  EXPECT_NE(std::string(lonely->last_error()).find("no peer"), std::string::npos) << lonely->last_error();
  EXPECT_EQ(lonely->stats().tx_errors, 1U);
  ASSERT_TRUE(lonely->add_peer(9));  // nobody listens there: not an error, as on CAN
  EXPECT_TRUE(lonely->send(numbered(1))) << lonely->last_error();
  EXPECT_TRUE(lonely->send(numbered(2))) << "no ICMP error surfaces on an unconnected socket";
  CanFrame bad{};
  bad.id = 0x800;  // not an 11-bit id
  EXPECT_FALSE(lonely->send(bad));
  EXPECT_NE(std::string(lonely->last_error()).find("malformed"), std::string::npos);
  EXPECT_FALSE(lonely->add_peer(lonely->local_port()));
  EXPECT_FALSE(lonely->add_peer(0));
}

TEST(UdpBus, PortInUse) {
  auto a = open_udp();
  fh::UdpEndpoint ep;
  ep.port = a->local_port();
  std::string err;
  EXPECT_EQ(fh::UdpBus::open(ep, {}, &err), nullptr);
  EXPECT_NE(err.find("bind"), std::string::npos) << err;
  EXPECT_NE(err.find("already has this port"), std::string::npos) << err;
}

TEST(UdpBus, ReceiveBufferRaised) {
  auto a = open_udp();
  EXPECT_GT(a->receive_buffer_bytes(), 100000) << "room for bursts";
}

TEST(UdpBus, LoggingBusWritesCandumpLinesForBothDirections) {
  Pair p;
  char* text = nullptr;
  std::size_t size = 0;
  std::FILE* mem = ::open_memstream(&text, &size);
  ASSERT_NE(mem, nullptr);
  {
    fh::CandumpWriter log(mem, "vcan0");
    fh::LoggingBus logged_a(*p.a, log);
    fh::LoggingBus logged_b(*p.b, log);
    fh::Bus& bus = logged_a;  // use through the interface
    const CanFrame f = one_of_each()[2];
    ASSERT_TRUE(bus.send(f));
    CanFrame got;
    ASSERT_EQ(logged_b.receive(&got, 1, kWaitUs), 1);
    EXPECT_EQ(log.lines(), 2U);
    std::fflush(mem);
  }
  std::fclose(mem);
  std::string all(text, size);
  std::free(text);
  const std::size_t nl = all.find('\n');
  ASSERT_NE(nl, std::string::npos);
  fh::CandumpRecord tx, rx;
  std::string err;
  ASSERT_TRUE(fh::parse_candump_line(all.substr(0, nl), &tx, &err)) << err;
  ASSERT_TRUE(fh::parse_candump_line(all.substr(nl + 1), &rx, &err)) << err;
  EXPECT_TRUE(fh::same_frame(tx.frame, rx.frame));
  EXPECT_EQ(all.substr(0, nl).substr(all.find(')') + 1), " vcan0 200#B203C0DA00640000");
  EXPECT_LE(tx.stamp_ns, rx.stamp_ns) << "stamped before sending, so never after the receiver's kernel stamp";
}
