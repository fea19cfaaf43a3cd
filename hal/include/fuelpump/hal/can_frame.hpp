#pragma once
// The portable CAN / CAN FD frame every layer of the project passes around: the
// codecs (hal/protocol), the Linux transports (hal/linux) and, later, the MCU's
// FDCAN driver. No OS, no heap; usable on the Cortex-M4F.
//
//   id    11-bit identifier, or a 29-bit one with kCanEffFlag set (the Linux
//         CAN_EFF_FLAG convention, so the value maps 1:1 to can_id). Our protocol
//         uses 11-bit identifiers only.
//   len   payload length in bytes: 0..8 for classic CAN 2.0; for CAN FD one of
//         0..8, 12, 16, 20, 24, 32, 48, 64.
//   fd    true for a CAN FD frame (sent with bit-rate switch).
//   data  payload; bytes at and beyond len are don't-care but kept zero by
//         everything in hal/.
#include <cstdint>

namespace fuelpump::hal {

inline constexpr std::uint32_t kCanEffFlag = 0x80000000U;  // 29-bit identifier
inline constexpr std::uint32_t kCanSffMask = 0x000007FFU;
inline constexpr std::uint32_t kCanEffMask = 0x1FFFFFFFU;
inline constexpr std::uint8_t kClassicMaxLen = 8;
inline constexpr std::uint8_t kFdMaxLen = 64;

struct CanFrame {
  std::uint32_t id = 0;
  std::uint8_t len = 0;
  bool fd = false;
  std::uint8_t data[kFdMaxLen] = {};
};

// True for the lengths a CAN FD DLC can express (0..8, 12, 16, 20, 24, 32, 48, 64).
constexpr bool is_valid_fd_length(unsigned len) {
  return len <= 8U || len == 12U || len == 16U || len == 20U || len == 24U || len == 32U || len == 48U ||
         len == 64U;
}

// Identifier, length and kind are consistent (what a controller could put on a bus).
constexpr bool is_well_formed(const CanFrame& f) {
  const bool ext = (f.id & kCanEffFlag) != 0U;
  const std::uint32_t raw = f.id & ~kCanEffFlag;
  if (ext ? raw > kCanEffMask : raw > kCanSffMask) return false;
  return f.fd ? is_valid_fd_length(f.len) : f.len <= kClassicMaxLen;
}

// DLC (0..15) <-> length, ISO 11898-1:2015.
constexpr std::uint8_t fd_dlc_to_len(std::uint8_t dlc) {
  constexpr std::uint8_t kLen[16] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64};
  return kLen[dlc & 0x0FU];
}
constexpr std::uint8_t fd_len_to_dlc(std::uint8_t len) {  // smallest DLC that holds len bytes
  std::uint8_t dlc = 0;
  while (dlc < 15U && fd_dlc_to_len(dlc) < len) ++dlc;
  return dlc;
}

// Same id, kind, length and payload bytes (bytes beyond len ignored).
constexpr bool same_frame(const CanFrame& a, const CanFrame& b) {
  if (a.id != b.id || a.fd != b.fd || a.len != b.len) return false;
  for (unsigned i = 0; i < a.len && i < kFdMaxLen; ++i) {
    if (a.data[i] != b.data[i]) return false;
  }
  return true;
}

}  // namespace fuelpump::hal
