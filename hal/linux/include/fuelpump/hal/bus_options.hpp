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
  // UDP: also filter rx_ids in the kernel (a classic BPF socket filter, as
  // SocketCAN's CAN_RAW_FILTER), so frames of other identifiers never wake the
  // process. They are then not counted in BusStats::rx_filtered (the kernel
  // drops them before any read); datagrams that are not 72 bytes long still
  // reach user space and are counted as dropped. For a process that needs only a
  // few of the frames on a busy bus (the HIL engine controller and the 20 kHz
  // PwmCommands). SocketCAN always filters in the kernel.
  bool filter_in_kernel = false;
  // UDP with filter_in_kernel, a cost hint only: of the frames of identifier
  // subsample_id, the kernel passes those whose first four data bytes (a
  // little-endian frame counter, as SensorFrame's FrameCounter) modulo
  // subsample_modulus are below subsample_first, and drops the rest before they
  // wake the process (not counted, as any frame the kernel filter drops). A
  // transport without such a filter (SocketCAN, UDP without filter_in_kernel)
  // delivers them all, so a receiver must work either way. Modulus 0: off.
  // For the HIL engine controller, which acts on 2 SensorFrames of 10 in lockstep.
  std::uint32_t subsample_id = 0;
  std::uint32_t subsample_modulus = 0;
  std::uint32_t subsample_first = 0;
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
