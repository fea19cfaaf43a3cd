#pragma once
// Signal and message definitions in the form a DBC file states them, and the bit
// access they imply. Byte order is always Intel (little-endian, DBC "@1"): the start
// bit is the position of the signal's least significant bit, bit k of the payload
// being bit (k % 8) of byte k / 8. Physical value = raw * factor + offset.
// IEEE float32 signals (DBC SIG_VALTYPE_ ... 1) carry the raw bits of a float.
//
// constexpr throughout: the tables in messages.hpp are checked at compile time
// (static_assert(valid(def))) and the codecs fold start bits and lengths into
// constants. No OS, no heap, no libm.
#include <cstddef>
#include <cstdint>

namespace fuelpump::protocol {

// Round half away from zero (no libm).
constexpr std::int64_t round_half_away(double x) {
  return x >= 0.0 ? static_cast<std::int64_t>(x + 0.5) : -static_cast<std::int64_t>(-x + 0.5);
}

struct ValueName {
  std::uint32_t value;
  const char* name;
};

struct SignalDef {
  const char* name;
  std::uint16_t start_bit;   // Intel: position of the LSB
  std::uint8_t length;       // bits, 1..64
  bool is_signed;            // DBC '-' (two's complement); also set for float32 signals
  double factor;
  double offset;
  double min;                // physical range as the DBC states it
  double max;
  const char* unit;
  bool is_float;             // IEEE 754 float32 (SIG_VALTYPE_ 1)
  const ValueName* values = nullptr;  // DBC VAL_ entries, if any
  std::uint8_t value_count = 0;
  // Raw limits of [min, max] for the range-checked signals (integer, < 64 bits),
  // computed once with the constexpr table: on the MCU (an M4F's FPU is single
  // precision) two soft-double divisions per signal and frame cost thousands of
  // instructions in the fast step.
  std::int64_t raw_min = !is_float && length < 64U ? round_half_away((min - offset) / factor) : 0;
  std::int64_t raw_max = !is_float && length < 64U ? round_half_away((max - offset) / factor) : 0;
};

struct MessageDef {
  const char* name;
  std::uint32_t id;          // 11-bit identifier
  std::uint8_t length;       // bytes (the only length a receiver accepts)
  bool fd;                   // CAN FD frame (DBC VFrameFormat StandardCAN_FD)
  const char* sender;        // DBC node
  const char* receiver;      // DBC node receiving every signal of the message
  std::uint32_t cycle_us;    // DBC FpCycleTimeUs
  std::uint16_t e2e_data_id; // DBC FpE2eDataId; 0 = no E2E header
  std::uint8_t e2e_max_delta;  // DBC FpE2eMaxDeltaCounter (E2E messages)
  std::uint16_t timeout_ms;  // DBC FpTimeoutMs; 0 = none
  const SignalDef* signals;
  std::uint8_t signal_count;

  constexpr bool has_e2e() const { return e2e_data_id != 0U; }
};

// One bit per payload bit: set where a signal lives. Bits not covered must be zero.
struct ByteMask {
  std::uint8_t v[64];
};

// ---- bit access -------------------------------------------------------------------

constexpr std::uint64_t low_mask(unsigned len) {
  return len >= 64U ? ~std::uint64_t{0} : (std::uint64_t{1} << len) - 1U;
}

constexpr std::uint64_t get_bits(const std::uint8_t* d, unsigned start, unsigned len) {
  std::uint64_t v = 0;
  unsigned bit = start;
  unsigned done = 0;
  while (done < len) {
    const unsigned off = bit & 7U;
    const unsigned take = (8U - off) < (len - done) ? (8U - off) : (len - done);
    const std::uint64_t part = (static_cast<std::uint64_t>(d[bit >> 3U]) >> off) & low_mask(take);
    v |= part << done;
    bit += take;
    done += take;
  }
  return v;
}

constexpr void set_bits(std::uint8_t* d, unsigned start, unsigned len, std::uint64_t value) {
  unsigned bit = start;
  unsigned done = 0;
  while (done < len) {
    const unsigned off = bit & 7U;
    const unsigned take = (8U - off) < (len - done) ? (8U - off) : (len - done);
    const auto m = static_cast<unsigned>(low_mask(take) << off);
    const auto part = static_cast<unsigned>(((value >> done) & low_mask(take)) << off);
    std::uint8_t& byte = d[bit >> 3U];
    byte = static_cast<std::uint8_t>((byte & ~m) | part);
    bit += take;
    done += take;
  }
}

constexpr std::int64_t sign_extend(std::uint64_t raw, unsigned len) {
  if (len >= 64U) return static_cast<std::int64_t>(raw);
  const std::uint64_t sign = std::uint64_t{1} << (len - 1U);
  return (raw & sign) != 0U ? static_cast<std::int64_t>(raw | ~low_mask(len)) : static_cast<std::int64_t>(raw);
}

// Raw values the field can hold.
constexpr std::int64_t field_raw_min(const SignalDef& s) {
  return s.is_signed ? -static_cast<std::int64_t>(std::uint64_t{1} << (s.length - 1U)) : 0;
}
constexpr std::int64_t field_raw_max(const SignalDef& s) {
  return s.is_signed ? static_cast<std::int64_t>((std::uint64_t{1} << (s.length - 1U)) - 1U)
                     : static_cast<std::int64_t>(low_mask(s.length));
}

// Whether a signal's physical range is enforced on receipt: every integer signal
// shorter than 64 bits. Float32 signals (the HIL link) are taken as they come, NaN
// included, so that lockstep HIL equals the in-process simulation; 64-bit fields
// (the time stamp) span their full range.
constexpr bool range_checked(const SignalDef& s) { return !s.is_float && s.length < 64U; }

// Raw limits of the physical range [min, max] (range-checked signals only).
constexpr std::int64_t range_raw_min(const SignalDef& s) { return s.raw_min; }
constexpr std::int64_t range_raw_max(const SignalDef& s) { return s.raw_max; }

constexpr std::int64_t read_raw(const SignalDef& s, const std::uint8_t* d) {
  const std::uint64_t u = get_bits(d, s.start_bit, s.length);
  return s.is_signed ? sign_extend(u, s.length) : static_cast<std::int64_t>(u);
}

// ---- table checks (compile time) -------------------------------------------------

constexpr bool near_integer(double x) {
  const double r = static_cast<double>(round_half_away(x));
  const double d = x - r;
  return d < 1e-6 && d > -1e-6;
}

constexpr bool valid_signal(const SignalDef& s, unsigned payload_bits) {
  if (s.length < 1U || s.length > 64U) return false;
  if (static_cast<unsigned>(s.start_bit) + s.length > payload_bits) return false;
  if (s.is_float) return s.length == 32U && s.is_signed && s.factor == 1.0 && s.offset == 0.0;
  if (!(s.factor > 0.0) || !(s.min <= s.max)) return false;
  if (!range_checked(s)) return true;
  // The range ends are whole raw steps and lie inside what the field holds.
  const double lo = (s.min - s.offset) / s.factor;
  const double hi = (s.max - s.offset) / s.factor;
  if (!near_integer(lo) || !near_integer(hi)) return false;
  return range_raw_min(s) >= field_raw_min(s) && range_raw_max(s) <= field_raw_max(s);
}

constexpr bool overlaps(const SignalDef& a, const SignalDef& b) {
  const unsigned a0 = a.start_bit, a1 = a0 + a.length;
  const unsigned b0 = b.start_bit, b1 = b0 + b.length;
  return a0 < b1 && b0 < a1;
}

constexpr bool valid(const MessageDef& m) {
  if (m.fd ? !(m.length == 12U || m.length == 16U || m.length == 20U || m.length == 24U || m.length == 32U ||
               m.length == 48U || m.length == 64U)
           : m.length != 8U) {
    return false;
  }
  // (No pointer comparisons here: GCC does not fold them under -fsanitize.)
  if (m.id > 0x7FFU || m.signal_count == 0U) return false;
  const unsigned bits = 8U * m.length;
  for (unsigned i = 0; i < m.signal_count; ++i) {
    if (!valid_signal(m.signals[i], bits)) return false;
    for (unsigned j = i + 1U; j < m.signal_count; ++j) {
      if (overlaps(m.signals[i], m.signals[j])) return false;
    }
  }
  if (m.has_e2e()) {
    // Profile-1 style header: byte 0 CRC, low nibble of byte 1 the alive counter.
    if (m.fd || m.signal_count < 2U) return false;
    const SignalDef& crc = m.signals[0];
    const SignalDef& alive = m.signals[1];
    if (crc.start_bit != 0U || crc.length != 8U || alive.start_bit != 8U || alive.length != 4U) return false;
    if (m.e2e_max_delta < 1U || m.e2e_max_delta > 14U) return false;
  }
  return true;
}

constexpr ByteMask used_mask(const MessageDef& m) {
  ByteMask mask{};
  for (unsigned i = 0; i < m.signal_count; ++i) set_bits(mask.v, m.signals[i].start_bit, m.signals[i].length, ~std::uint64_t{0});
  return mask;
}

}  // namespace fuelpump::protocol
