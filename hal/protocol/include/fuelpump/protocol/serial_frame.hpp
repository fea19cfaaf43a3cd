#pragma once
// Packets on a byte stream (a UART): COBS framing with a CRC-16, the same code on
// the MCU and on the host. No OS, no heap, no exceptions.
//
// On the wire, one packet is
//     COBS( payload || crc16_be(payload) ) 0x00
// COBS (Cheshire & Baker, "Consistent Overhead Byte Stuffing", IEEE/ACM ToN 1999)
// removes every 0x00 from the encoded bytes, so 0x00 marks the end of a packet and
// nothing else. A lost, inserted or changed byte spoils at most the packet it is
// in (the CRC or the COBS structure says so) and the decoder is back in step at the
// next 0x00: no length field to lose sync on. CRC-16/CCITT-FALSE (polynomial
// 0x1021, init 0xFFFF, no reflection, no final XOR; check value 0x29B1 for
// "123456789"), big-endian after the payload: Hamming distance 4 on packets of
// this size, so every 1-, 2- and 3-bit error is caught.
//
// The payload's first byte is its type (PacketType). The CAN frame packet (kCan)
// carries one hal::CanFrame: id (u32 LE), flags (bit 0: CAN FD), len, data[len].
// Other types belong to the link that uses them (the FIL board's step records,
// tools/fil/README.md).
#include <cstddef>
#include <cstdint>

#include "fuelpump/hal/can_frame.hpp"

namespace fuelpump::protocol::serial {

inline constexpr std::size_t kMaxPayload = 128;  // type byte included
// COBS adds one byte per 254 and one at the start; then the CRC and the delimiter.
inline constexpr std::size_t kMaxEncoded = kMaxPayload + 2U + (kMaxPayload + 2U) / 254U + 1U + 1U;

enum class PacketType : std::uint8_t {
  kCan = 0x01,          // one CAN frame, either direction
  kStepRecord = 0x02,   // MCU -> host: what the drive knew at one step
  kCounters = 0x03,     // MCU -> host: the firmware's counters (answer to kReport)
  kReport = 0x04,       // host -> MCU: send kCounters now
};

// ---- CRC-16/CCITT-FALSE -----------------------------------------------------
struct Crc16Table {
  std::uint16_t v[256];
};
constexpr Crc16Table make_crc16_table() {
  Crc16Table t{};
  for (unsigned i = 0; i < 256U; ++i) {
    unsigned r = i << 8U;
    for (int b = 0; b < 8; ++b) r = (r & 0x8000U) != 0U ? ((r << 1U) ^ 0x1021U) & 0xFFFFU : (r << 1U) & 0xFFFFU;
    t.v[i] = static_cast<std::uint16_t>(r);
  }
  return t;
}
inline constexpr Crc16Table kCrc16Table = make_crc16_table();

constexpr std::uint16_t crc16_ccitt(const std::uint8_t* data, std::size_t n) {
  std::uint16_t r = 0xFFFFU;
  for (std::size_t i = 0; i < n; ++i) {
    r = static_cast<std::uint16_t>((r << 8U) ^ kCrc16Table.v[((r >> 8U) ^ data[i]) & 0xFFU]);
  }
  return r;
}

// ---- encoder ----------------------------------------------------------------
// Encodes payload[0..n) into out (capacity cap), delimiter included. Returns the
// bytes written, 0 if n is 0 or above kMaxPayload or out is too small.
inline std::size_t encode_packet(const std::uint8_t* payload, std::size_t n, std::uint8_t* out, std::size_t cap) {
  if (n == 0U || n > kMaxPayload || cap < n + 2U + (n + 2U) / 254U + 2U) return 0;
  const std::uint16_t crc = crc16_ccitt(payload, n);
  std::size_t code_at = 0;  // where the current block's code byte goes
  std::size_t w = 1;
  std::uint8_t code = 1;
  auto put = [&](std::uint8_t b) {
    if (b != 0U) {
      out[w++] = b;
      ++code;
    }
    if (b == 0U || code == 0xFFU) {  // end of a block: a zero, or 254 non-zero bytes
      out[code_at] = code;
      code_at = w++;
      code = 1;
    }
  };
  for (std::size_t i = 0; i < n; ++i) put(payload[i]);
  put(static_cast<std::uint8_t>(crc >> 8U));
  put(static_cast<std::uint8_t>(crc & 0xFFU));
  out[code_at] = code;
  out[w++] = 0x00U;
  return w;
}

// ---- decoder ----------------------------------------------------------------
enum class DecodeStatus : std::uint8_t {
  kNone,       // byte taken, no packet ended
  kPacket,     // a good packet: payload()/size() until the next push()
  kEmpty,      // 0x00 with nothing before it (line idle or resync): not an error
  kBadCobs,    // the COBS structure is broken (a lost or changed byte)
  kBadCrc,     // the CRC does not match
  kTooLong,    // a packet longer than kMaxPayload (or no delimiter for that long)
};

struct DecodeCounters {
  std::uint32_t packets = 0;
  std::uint32_t bad_cobs = 0;
  std::uint32_t bad_crc = 0;
  std::uint32_t too_long = 0;
  std::uint32_t total_errors() const { return bad_cobs + bad_crc + too_long; }
};

// Takes the stream byte by byte; in step again at every 0x00.
class Decoder {
 public:
  DecodeStatus push(std::uint8_t b) {
    if (b != 0U) {
      if (overflow_) return DecodeStatus::kNone;  // skip to the next delimiter
      if (len_ == sizeof buf_) {
        overflow_ = true;
        ++n_.too_long;
        return DecodeStatus::kTooLong;
      }
      buf_[len_++] = b;
      return DecodeStatus::kNone;
    }
    const std::size_t len = len_;
    len_ = 0;
    if (overflow_) {
      overflow_ = false;
      return DecodeStatus::kNone;  // counted when it overflowed
    }
    if (len == 0U) return DecodeStatus::kEmpty;
    // Decode in place: the output never runs ahead of the input.
    std::size_t r = 0, w = 0;
    while (r < len) {
      const std::uint8_t code = buf_[r++];
      if (r - 1U + code > len) {  // the block runs past the packet's end
        ++n_.bad_cobs;
        return DecodeStatus::kBadCobs;
      }
      for (std::uint8_t i = 1; i < code; ++i) buf_[w++] = buf_[r++];
      if (code != 0xFFU && r < len) buf_[w++] = 0x00U;
    }
    if (w < 3U) {  // a type byte and the CRC at least
      ++n_.bad_cobs;
      return DecodeStatus::kBadCobs;
    }
    const std::size_t n = w - 2U;
    if (n > kMaxPayload) {
      ++n_.too_long;
      return DecodeStatus::kTooLong;
    }
    const std::uint16_t got = static_cast<std::uint16_t>((buf_[n] << 8U) | buf_[n + 1U]);
    if (crc16_ccitt(buf_, n) != got) {
      ++n_.bad_crc;
      return DecodeStatus::kBadCrc;
    }
    size_ = n;
    ++n_.packets;
    return DecodeStatus::kPacket;
  }

  const std::uint8_t* payload() const { return buf_; }
  std::size_t size() const { return size_; }
  const DecodeCounters& counters() const { return n_; }

 private:
  std::uint8_t buf_[kMaxEncoded];
  std::size_t len_ = 0;
  std::size_t size_ = 0;
  bool overflow_ = false;
  DecodeCounters n_{};
};

// ---- the CAN frame packet -----------------------------------------------------
inline constexpr std::size_t kCanHeaderBytes = 7;  // type, id (4), flags, len

// Payload of a kCan packet for f; returns its size (0 for a frame that is not well formed).
inline std::size_t put_can(const hal::CanFrame& f, std::uint8_t* p, std::size_t cap) {
  if (!hal::is_well_formed(f) || cap < kCanHeaderBytes + f.len) return 0;
  p[0] = static_cast<std::uint8_t>(PacketType::kCan);
  for (unsigned i = 0; i < 4U; ++i) p[1U + i] = static_cast<std::uint8_t>(f.id >> (8U * i));
  p[5] = f.fd ? 1U : 0U;
  p[6] = f.len;
  for (unsigned i = 0; i < f.len; ++i) p[kCanHeaderBytes + i] = f.data[i];
  return kCanHeaderBytes + f.len;
}

// A kCan payload back into f; false if it is not one, or not a well-formed frame.
inline bool get_can(const std::uint8_t* p, std::size_t n, hal::CanFrame& f) {
  if (n < kCanHeaderBytes || p[0] != static_cast<std::uint8_t>(PacketType::kCan)) return false;
  if ((p[5] & ~1U) != 0U || n != kCanHeaderBytes + p[6] || p[6] > hal::kFdMaxLen) return false;
  hal::CanFrame g{};
  for (unsigned i = 0; i < 4U; ++i) g.id |= static_cast<std::uint32_t>(p[1U + i]) << (8U * i);
  g.fd = p[5] != 0U;
  g.len = p[6];
  for (unsigned i = 0; i < g.len; ++i) g.data[i] = p[kCanHeaderBytes + i];
  if (!hal::is_well_formed(g)) return false;
  f = g;
  return true;
}

// Little-endian words for the other packet types (records of u32 and float32 fields).
inline void put_u32(std::uint8_t* p, std::uint32_t v) {
  for (unsigned i = 0; i < 4U; ++i) p[i] = static_cast<std::uint8_t>(v >> (8U * i));
}
inline std::uint32_t get_u32(const std::uint8_t* p) {
  std::uint32_t v = 0;
  for (unsigned i = 0; i < 4U; ++i) v |= static_cast<std::uint32_t>(p[i]) << (8U * i);
  return v;
}

}  // namespace fuelpump::protocol::serial
