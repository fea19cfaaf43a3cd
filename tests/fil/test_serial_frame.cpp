// The serial framing of the FIL link (hal/protocol/.../serial_frame.hpp): COBS with
// a CRC-16, robust to a lost, changed or extra byte.
#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <vector>

#include "fuelpump/protocol/serial_frame.hpp"

namespace ps = fuelpump::protocol::serial;
using Bytes = std::vector<std::uint8_t>;

namespace {

Bytes encode(const Bytes& payload) {
  Bytes out(ps::kMaxEncoded);
  const std::size_t n = ps::encode_packet(payload.data(), payload.size(), out.data(), out.size());
  out.resize(n);
  return out;
}

// Every packet the decoder finds in the stream, and the decoder's counters.
struct Decoded {
  std::vector<Bytes> packets;
  ps::DecodeCounters counters;
};
Decoded decode_stream(const Bytes& stream) {
  ps::Decoder d;
  Decoded r;
  for (std::uint8_t b : stream) {
    if (d.push(b) == ps::DecodeStatus::kPacket) r.packets.emplace_back(d.payload(), d.payload() + d.size());
  }
  r.counters = d.counters();
  return r;
}

Bytes random_payload(std::mt19937& rng, std::size_t n, int zero_percent) {
  Bytes p(n);
  std::uniform_int_distribution<int> byte(1, 255), pct(0, 99);
  for (auto& b : p) b = pct(rng) < zero_percent ? 0 : static_cast<std::uint8_t>(byte(rng));
  return p;
}

}  // namespace

TEST(SerialFrame, Crc16CheckValue) {
  const std::uint8_t check[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(ps::crc16_ccitt(check, sizeof check), 0x29B1);  // CRC-16/CCITT-FALSE catalogue value
}

TEST(SerialFrame, EncodedPacketHasNoZeroButItsDelimiter) {
  std::mt19937 rng(1);
  for (std::size_t n = 1; n <= ps::kMaxPayload; ++n) {
    const Bytes e = encode(random_payload(rng, n, 30));
    ASSERT_GE(e.size(), n + 4U);
    EXPECT_EQ(e.back(), 0x00);
    for (std::size_t i = 0; i + 1U < e.size(); ++i) ASSERT_NE(e[i], 0x00) << "n " << n << " at " << i;
  }
}

TEST(SerialFrame, RoundTripEveryLengthAndZeroDensity) {
  std::mt19937 rng(2);
  for (int zeros : {0, 5, 50, 100}) {
    for (std::size_t n = 1; n <= ps::kMaxPayload; ++n) {
      const Bytes p = random_payload(rng, n, zeros);
      const Decoded d = decode_stream(encode(p));
      ASSERT_EQ(d.packets.size(), 1U) << "n " << n << " zeros " << zeros;
      EXPECT_EQ(d.packets[0], p);
      EXPECT_EQ(d.counters.total_errors(), 0U);
    }
  }
}

TEST(SerialFrame, RefusesWhatDoesNotFit) {
  Bytes p(ps::kMaxPayload + 1U, 7);
  Bytes out(2 * ps::kMaxEncoded);
  EXPECT_EQ(ps::encode_packet(p.data(), p.size(), out.data(), out.size()), 0U);
  EXPECT_EQ(ps::encode_packet(p.data(), 0, out.data(), out.size()), 0U);
  EXPECT_EQ(ps::encode_packet(p.data(), 10, out.data(), 12), 0U);  // needs 10 + 2 + 1 + 1
  EXPECT_EQ(ps::encode_packet(p.data(), 10, out.data(), 14), 14U);
}

// A byte lost anywhere spoils only its own packet; the next one decodes.
TEST(SerialFrame, LostByteSpoilsOnlyItsPacket) {
  std::mt19937 rng(3);
  const Bytes a = random_payload(rng, 71, 20), b = random_payload(rng, 77, 20), c = random_payload(rng, 40, 20);
  const Bytes ea = encode(a), eb = encode(b), ec = encode(c);
  for (std::size_t lost = 0; lost + 1U < eb.size(); ++lost) {  // every byte but the delimiter
    Bytes stream = ea;
    for (std::size_t i = 0; i < eb.size(); ++i) {
      if (i != lost) stream.push_back(eb[i]);
    }
    stream.insert(stream.end(), ec.begin(), ec.end());
    const Decoded d = decode_stream(stream);
    ASSERT_EQ(d.packets.size(), 2U) << "lost byte " << lost;
    EXPECT_EQ(d.packets[0], a);
    EXPECT_EQ(d.packets[1], c);
    EXPECT_EQ(d.counters.total_errors(), 1U) << "lost byte " << lost;
  }
  // The delimiter lost: two packets run into one, which is refused; the third decodes.
  Bytes stream = ea;
  stream.insert(stream.end(), eb.begin(), eb.end() - 1);
  stream.insert(stream.end(), ec.begin(), ec.end());
  const Decoded d = decode_stream(stream);
  ASSERT_EQ(d.packets.size(), 1U);
  EXPECT_EQ(d.packets[0], a);
  EXPECT_EQ(d.counters.total_errors(), 1U);
}

// Every single-bit error and every changed byte is caught (CRC or COBS structure).
TEST(SerialFrame, CorruptedBitIsRejectedAndCounted) {
  std::mt19937 rng(4);
  const Bytes p = random_payload(rng, 71, 20);
  const Bytes e = encode(p);
  for (std::size_t i = 0; i + 1U < e.size(); ++i) {
    for (int bit = 0; bit < 8; ++bit) {
      Bytes s = e;
      s[i] = static_cast<std::uint8_t>(s[i] ^ (1U << bit));
      const Decoded d = decode_stream(s);
      // a flip to 0x00 cuts the packet in two: both halves refused
      EXPECT_TRUE(d.packets.empty()) << "byte " << i << " bit " << bit;
      EXPECT_GE(d.counters.total_errors(), 1U);
    }
  }
  // a payload bit: the structure is intact, the CRC says no
  Bytes s = e;
  s[10] = static_cast<std::uint8_t>(s[10] == 0x01 ? 0x03 : s[10] ^ 0x01);
  EXPECT_EQ(decode_stream(s).counters.bad_crc, 1U);
}

TEST(SerialFrame, NoiseWithoutDelimiterIsBoundedAndResyncs) {
  Bytes s(1000, 0x55);  // never a 0x00: the decoder must not grow or hang
  const Bytes p = {1, 2, 3, 0, 5};
  const Bytes e = encode(p);
  s.push_back(0x00);
  s.insert(s.end(), e.begin(), e.end());
  const Decoded d = decode_stream(s);
  EXPECT_EQ(d.counters.too_long, 1U);
  ASSERT_EQ(d.packets.size(), 1U);
  EXPECT_EQ(d.packets[0], p);
  // idle delimiters are not errors
  EXPECT_EQ(decode_stream(Bytes(5, 0x00)).counters.total_errors(), 0U);
}

TEST(SerialFrame, CanFramePacketRoundTrip) {
  fuelpump::hal::CanFrame f{};
  f.id = 0x101;
  f.fd = true;
  f.len = 48;
  for (unsigned i = 0; i < f.len; ++i) f.data[i] = static_cast<std::uint8_t>(i * 37U);
  std::uint8_t p[ps::kMaxPayload];
  const std::size_t n = ps::put_can(f, p, sizeof p);
  ASSERT_EQ(n, ps::kCanHeaderBytes + 48U);
  const Decoded d = decode_stream(encode(Bytes(p, p + n)));
  ASSERT_EQ(d.packets.size(), 1U);
  fuelpump::hal::CanFrame g{};
  ASSERT_TRUE(ps::get_can(d.packets[0].data(), d.packets[0].size(), g));
  EXPECT_TRUE(fuelpump::hal::same_frame(f, g));

  // classic frame, extended id
  f = {};
  f.id = 0x1234567U | fuelpump::hal::kCanEffFlag;
  f.len = 8;
  f.data[3] = 9;
  ASSERT_EQ(ps::put_can(f, p, sizeof p), ps::kCanHeaderBytes + 8U);
  ASSERT_TRUE(ps::get_can(p, ps::kCanHeaderBytes + 8U, g));
  EXPECT_TRUE(fuelpump::hal::same_frame(f, g));
}

TEST(SerialFrame, CanFramePacketRefusesMalformed) {
  fuelpump::hal::CanFrame f{};
  f.id = 0x200;
  f.len = 8;
  std::uint8_t p[ps::kMaxPayload];
  const std::size_t n = ps::put_can(f, p, sizeof p);
  fuelpump::hal::CanFrame g{};
  EXPECT_FALSE(ps::get_can(p, n - 1U, g));  // length does not match len
  p[6] = 12;                                 // 12 bytes in a classic frame
  EXPECT_FALSE(ps::get_can(p, ps::kCanHeaderBytes + 12U, g));
  p[6] = 8;
  p[5] = 2;  // unknown flag
  EXPECT_FALSE(ps::get_can(p, n, g));
  p[5] = 0;
  p[0] = static_cast<std::uint8_t>(ps::PacketType::kStepRecord);
  EXPECT_FALSE(ps::get_can(p, n, g));
  f.len = 9;  // not well formed: not encoded
  EXPECT_EQ(ps::put_can(f, p, sizeof p), 0U);
}
