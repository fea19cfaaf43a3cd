#pragma once
// End-to-end protection of the command link, AUTOSAR E2E profile 1 style.
//
// Header (classic 8-byte frames, FuelCommand and DriveControl):
//   byte 0            CRC-8 SAE J1850 (poly 0x1D, init 0xFF, final XOR 0xFF) over
//                     Data ID low byte, Data ID high byte, then bytes 1..7
//   byte 1 bits 0..3  alive counter 0..14, +1 per frame, 14 -> 0; 15 is invalid
//   byte 1 bits 4..7  reserved, 0
// The Data ID (FuelCommand 0x0F20, DriveControl 0x0F21) is never sent; it makes a
// frame of one message fail the CRC of any other.
//
// Receiver rules, checked in this order; every rejection is counted per reason and
// the frame is never applied:
//   1. unknown identifier                       -> kUnknownId
//   2. not classic CAN with exactly 8 bytes     -> kBadLength
//   3. CRC mismatch                             -> kBadCrc
//   4. alive counter 15                         -> kBadCounter
//   5. sequence, delta = (counter - reference) mod 15:
//        delta 0                                -> kRepeated (reference kept)
//        delta 1 .. max_delta (2)               -> in sequence; delta - 1 frames
//                                                  counted as lost_frames()
//        delta > max_delta                      -> kLost. The receiver resynchronises
//                                                  on this frame: its counter becomes the
//                                                  reference, so the next frame (counter
//                                                  + 1 .. + max_delta) is accepted again.
//      No reference while the message is stale (start-up before the first accepted
//      frame, after reset(), or nothing accepted for the timeout): any valid counter
//      is taken as the reference (and the frame accepted if its content is valid).
//   6. a reserved bit set                       -> kBadReserved
//   7. a signal outside its DBC range           -> kOutOfRange
//   A frame that passes 1-4 and is not kRepeated always moves the reference (steps
//   6-7 reject the content, not the sequence).
// Timeout: stale(now) is true before the first accepted frame and once
// now - (time of the last accepted frame) >= timeout (50 ms for both messages),
// and whenever now is before that time (a stamp from the future: two time bases
// were mixed, so the message is not known to be fresh).
// Times are microseconds of one monotonic clock (uint64, no wrap in practice).
#include <cstdint>

#include "fuelpump/hal/can_frame.hpp"
#include "fuelpump/protocol/codec.hpp"
#include "fuelpump/protocol/crc8.hpp"
#include "fuelpump/protocol/messages.hpp"
#include "fuelpump/protocol/status.hpp"

namespace fuelpump::protocol {

inline constexpr std::uint8_t kAliveCounterMax = 14;
inline constexpr std::uint8_t kAliveCounterInvalid = 15;
inline constexpr std::uint8_t kAliveCounterModulus = 15;

constexpr std::uint8_t next_alive_counter(std::uint8_t c) {
  return c >= kAliveCounterMax ? std::uint8_t{0} : static_cast<std::uint8_t>(c + 1U);
}

// CRC of an 8-byte E2E frame (byte 0 excluded).
constexpr std::uint8_t e2e_crc(std::uint16_t data_id, const std::uint8_t* data8) {
  std::uint8_t reg = kCrc8Init;
  reg = crc8_update(reg, static_cast<std::uint8_t>(data_id & 0xFFU));
  reg = crc8_update(reg, static_cast<std::uint8_t>(data_id >> 8U));
  reg = crc8_update(reg, data8 + 1, 7);
  return static_cast<std::uint8_t>(reg ^ kCrc8XorOut);
}

// Writes the alive counter (low nibble of byte 1, high nibble kept) and then the CRC.
constexpr void e2e_protect(std::uint16_t data_id, std::uint8_t counter, std::uint8_t* data8) {
  data8[1] = static_cast<std::uint8_t>((data8[1] & 0xF0U) | (counter & 0x0FU));
  data8[0] = e2e_crc(data_id, data8);
}

constexpr std::uint8_t e2e_counter(const std::uint8_t* data8) { return static_cast<std::uint8_t>(data8[1] & 0x0FU); }

// The sender side: the alive counter of one message.
class AliveCounter {
 public:
  constexpr std::uint8_t take() {
    const std::uint8_t c = next_;
    next_ = next_alive_counter(next_);
    return c;
  }
  constexpr std::uint8_t peek() const { return next_; }
  constexpr void reset(std::uint8_t next = 0) { next_ = next > kAliveCounterMax ? std::uint8_t{0} : next; }

 private:
  std::uint8_t next_ = 0;
};

// Sequence, timeout and counters of one E2E message (non-template core).
class E2eChannel {
 public:
  explicit constexpr E2eChannel(const MessageDef& def) : def_(&def) {}

  // All receiver rules above; counts the result. On kOk the caller may unpack.
  RxStatus check(const CanFrame& f, std::uint64_t now_us);
  bool stale(std::uint64_t now_us) const;
  void reset();  // back to start-up (counters kept)

  const MessageDef& def() const { return *def_; }
  bool ever_accepted() const { return has_accepted_; }
  std::uint64_t last_accept_us() const { return last_accept_us_; }
  std::uint8_t last_counter() const { return has_accepted_ ? last_counter_ : kAliveCounterInvalid; }
  std::uint32_t accepted() const { return accepted_; }
  std::uint32_t lost_frames() const { return lost_frames_; }   // skipped inside max delta
  std::uint32_t resyncs() const { return resyncs_; }           // kLost rejections that resynchronised
  const RejectCounters& rejects() const { return rejects_; }
  std::uint64_t timeout_us() const { return std::uint64_t{def_->timeout_ms} * 1000U; }

 private:
  RxStatus evaluate(const CanFrame& f, std::uint64_t now_us);  // check() without the counting

  const MessageDef* def_;
  bool has_ref_ = false;
  std::uint8_t ref_ = 0;
  bool has_accepted_ = false;
  std::uint8_t last_counter_ = kAliveCounterInvalid;
  std::uint64_t last_accept_us_ = 0;
  std::uint32_t accepted_ = 0;
  std::uint32_t lost_frames_ = 0;
  std::uint32_t resyncs_ = 0;
  RejectCounters rejects_{};
};

template <typename Msg>
struct RxResult {
  RxStatus status = RxStatus::kUnknownId;
  Msg value{};  // decoded only when status == kOk, default-constructed otherwise
  constexpr bool ok() const { return status == RxStatus::kOk; }
  constexpr const Msg* get() const { return ok() ? &value : nullptr; }
};

// One E2E message: E2eReceiver<FuelCommand>, E2eReceiver<DriveControl>.
template <typename Msg>
class E2eReceiver {
 public:
  constexpr E2eReceiver() : ch_(MessageOf<Msg>::def) {}

  RxResult<Msg> process(const CanFrame& f, std::uint64_t now_us) {
    RxResult<Msg> r;
    r.status = ch_.check(f, now_us);
    if (r.ok()) unpack(f, r.value);
    return r;
  }
  bool stale(std::uint64_t now_us) const { return ch_.stale(now_us); }
  void reset() { ch_.reset(); }
  const E2eChannel& channel() const { return ch_; }
  const RejectCounters& rejects() const { return ch_.rejects(); }

 private:
  E2eChannel ch_;
};

// The firmware's command input: routes FuelCommand and DriveControl to their
// receivers; any other identifier is kUnknownId (counted here once).
enum class CommandKind : std::uint8_t { kNone = 0, kFuel = 1, kControl = 2 };

struct CommandRx {
  RxStatus status = RxStatus::kUnknownId;
  CommandKind kind = CommandKind::kNone;  // which message the frame was (kNone for unknown id)
  FuelCommand fuel{};                     // valid when status == kOk && kind == kFuel
  DriveControl control{};                 // valid when status == kOk && kind == kControl
  constexpr bool ok() const { return status == RxStatus::kOk; }
};

class CommandReceiver {
 public:
  CommandRx process(const CanFrame& f, std::uint64_t now_us);

  bool fuel_stale(std::uint64_t now_us) const { return fuel_.stale(now_us); }
  bool control_stale(std::uint64_t now_us) const { return control_.stale(now_us); }
  const E2eReceiver<FuelCommand>& fuel() const { return fuel_; }
  const E2eReceiver<DriveControl>& control() const { return control_; }
  // Both messages together, plus unknown identifiers.
  RejectCounters rejects() const;
  // TelemetryStatus.rejected[] (low 5 bits of rejects()) and .last_counter.
  void fill_status(TelemetryStatus& s) const;
  void reset();

 private:
  E2eReceiver<FuelCommand> fuel_{};
  E2eReceiver<DriveControl> control_{};
  std::uint32_t unknown_id_ = 0;
};

}  // namespace fuelpump::protocol
