#pragma once
// Options shared by the Linux transports (SocketCAN and UDP).
#include <cstdint>
#include <vector>

namespace fuelpump::hal {

struct BusOptions {
  // Receive only these identifiers (exact match; 29-bit ones with kCanEffFlag).
  // Empty: receive everything. SocketCAN filters in the kernel (CAN_RAW_FILTER),
  // UDP in user space; either way other frames are never delivered.
  std::vector<std::uint32_t> rx_ids;
  // SocketCAN: CAN_RAW_RECV_OWN_MSGS (deliver our own frames back to us). Default
  // off, as on a real node. The UDP transport refuses it (it never echoes).
  bool receive_own = false;
  // How long send() may wait for room when the transmit queue is full (SocketCAN
  // ENOBUFS / EAGAIN) before it gives up and returns false. UDP never waits.
  int send_timeout_us = 1000;
  // Requested SO_RCVBUF in bytes (the kernel caps it at net.core.rmem_max).
  int rcvbuf_bytes = 1 << 20;
};

// Wall-clock time (CLOCK_REALTIME) in ns since the Unix epoch: the time base of
// SO_TIMESTAMP and of candump logs.
std::int64_t realtime_ns();

}  // namespace fuelpump::hal
