#pragma once
// Why a received frame was accepted or rejected. A rejected frame is never applied.
#include <cstdint>

namespace fuelpump::protocol {

enum class RxStatus : std::uint8_t {
  kOk = 0,
  kBadLength = 1,    // not the message's length, or the wrong kind (classic vs CAN FD)
  kUnknownId = 2,    // an identifier this receiver does not handle
  kBadCrc = 3,       // E2E CRC-8 over Data ID and bytes 1..7 does not match byte 0
  kBadCounter = 4,   // alive counter 15 (the invalid value)
  kRepeated = 5,     // alive counter equal to the last one received
  kLost = 6,         // alive counter jumped by more than the message's max delta
  kOutOfRange = 7,   // a signal outside the DBC range [min, max]
  kBadReserved = 8,  // a bit no signal covers (reserved bits, padding bytes) is not zero
};

inline constexpr unsigned kRejectReasonCount = 8;  // kBadLength .. kBadReserved

// Index of a rejection reason in per-reason counter arrays (0 .. kRejectReasonCount-1).
constexpr unsigned reject_index(RxStatus s) { return static_cast<unsigned>(s) - 1U; }

constexpr const char* to_string(RxStatus s) {
  switch (s) {
    case RxStatus::kOk: return "ok";
    case RxStatus::kBadLength: return "bad_length";
    case RxStatus::kUnknownId: return "unknown_id";
    case RxStatus::kBadCrc: return "bad_crc";
    case RxStatus::kBadCounter: return "bad_counter";
    case RxStatus::kRepeated: return "repeated";
    case RxStatus::kLost: return "lost";
    case RxStatus::kOutOfRange: return "out_of_range";
    case RxStatus::kBadReserved: return "bad_reserved";
  }
  return "?";
}

struct RejectCounters {
  std::uint32_t by_reason[kRejectReasonCount] = {};

  constexpr void count(RxStatus s) {
    if (s != RxStatus::kOk) ++by_reason[reject_index(s)];
  }
  constexpr std::uint32_t of(RxStatus s) const { return s == RxStatus::kOk ? 0U : by_reason[reject_index(s)]; }
  constexpr std::uint32_t total() const {
    std::uint32_t t = 0;
    for (std::uint32_t c : by_reason) t += c;
    return t;
  }
  constexpr void add(const RejectCounters& o) {
    for (unsigned i = 0; i < kRejectReasonCount; ++i) by_reason[i] += o.by_reason[i];
  }
};

}  // namespace fuelpump::protocol
