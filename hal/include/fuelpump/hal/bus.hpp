#pragma once
// The bus the application loops talk to: send one frame, receive a batch.
//
// A small abstract class, not a template parameter. Why: the transport is picked
// at run time from a string (make_bus("socketcan:vcan0" | "udp:...")), one process
// binary serves both transports, and tests and the candump logger wrap any bus
// (LoggingBus) without templating the whole application loop over the bus type.
// The price, one indirect call per frame, is nothing next to the system call
// behind it on Linux; on the MCU an FDCAN driver can implement the same class
// with a statically allocated object (no heap, no RTTI needed).
//
// Semantics every implementation keeps:
//   * send() queues one frame; false if it could not (error text in last_error()).
//     A frame nobody listens to is not an error (as on a real bus).
//   * receive() returns at once with what is queued, or waits up to timeout_us for
//     the first frame (0 = do not wait, < 0 = wait without limit), then takes up to
//     max frames without waiting again. Returns the count, 0 on timeout, -1 on
//     error. Frames arrive in the order they were sent by one sender.
//   * stamps_ns, when not null, receives one time stamp per frame: the kernel's
//     receive time (SO_TIMESTAMP) in nanoseconds since the Unix epoch, 0 if the
//     transport has none.
//   * A bus never delivers its own frames back unless it was opened with
//     receive_own (SocketCAN CAN_RAW_RECV_OWN_MSGS).
#include <cstdint>

#include "fuelpump/hal/can_frame.hpp"

namespace fuelpump::hal {

// Why a transport dropped what it received (UDP: a datagram that is not a frame
// of ours, e.g. a port scan or another program's traffic).
enum class RxDropReason : std::uint8_t {
  kWrongSize,       // not exactly one frame's datagram (short, long or truncated)
  kBadFlags,        // unknown frame-kind flags
  kReservedSet,     // reserved header bytes not 0
  kMalformedFrame,  // identifier or length impossible for the frame kind
  kPaddingSet,      // bytes beyond the length not 0
};
inline constexpr unsigned kRxDropReasonCount = 5;
inline constexpr const char* to_string(RxDropReason r) {
  switch (r) {
    case RxDropReason::kWrongSize: return "wrong_size";
    case RxDropReason::kBadFlags: return "bad_flags";
    case RxDropReason::kReservedSet: return "reserved_set";
    case RxDropReason::kMalformedFrame: return "malformed_frame";
    case RxDropReason::kPaddingSet: return "padding_set";
  }
  return "?";
}

struct BusStats {
  std::uint64_t tx_frames = 0;
  std::uint64_t rx_frames = 0;       // delivered to the caller
  std::uint64_t tx_errors = 0;       // send() returned false
  std::uint64_t rx_dropped = 0;      // malformed on the wire (UDP: bad datagram), never delivered
  std::uint64_t rx_filtered = 0;     // well formed but not in the receive filter (user-space filters)
  std::uint64_t rx_dropped_by[kRxDropReasonCount] = {};  // rx_dropped per RxDropReason (they sum to it)

  std::uint64_t dropped(RxDropReason r) const { return rx_dropped_by[static_cast<unsigned>(r)]; }
};

class Bus {
 public:
  Bus() = default;
  Bus(const Bus&) = delete;
  Bus& operator=(const Bus&) = delete;
  virtual ~Bus() = default;

  virtual bool send(const CanFrame& frame) = 0;
  virtual int receive(CanFrame* out, int max, int timeout_us, std::int64_t* stamps_ns) = 0;
  int receive(CanFrame* out, int max, int timeout_us) { return receive(out, max, timeout_us, nullptr); }

  // Interface name for logs: "vcan0" for SocketCAN, the spec string for others.
  virtual const char* name() const = 0;
  // Text of the last failure ("" if none). Valid until the next call on this bus.
  virtual const char* last_error() const = 0;
  virtual BusStats stats() const = 0;
};

}  // namespace fuelpump::hal
