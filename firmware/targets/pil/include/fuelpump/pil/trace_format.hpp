#pragma once
// Binary files of a PIL run, little endian, written and read identically on the host
// and on the target:
//   input trace   header{"FPPILIN"}  + record_count * record_bytes   (host -> target)
//   outputs       header{"FPPILOUT"} + record_count * record_bytes   (host and target)
//   cost          header{"FPPILCST"} + CostInfo + record_count * std::uint32_t
//                 instructions per step (target only)
#include <cstdint>
#include <cstring>

namespace fuelpump::pil {

inline constexpr std::uint32_t kTraceFormatVersion = 1;
inline constexpr std::uint32_t kMaxRecordBytes = 1024;

inline constexpr char kInputMagic[8] = {'F', 'P', 'P', 'I', 'L', 'I', 'N', '\0'};
inline constexpr char kOutputMagic[8] = {'F', 'P', 'P', 'I', 'L', 'O', 'U', 'T'};
inline constexpr char kCostMagic[8] = {'F', 'P', 'P', 'I', 'L', 'C', 'S', 'T'};

struct TraceHeader {
  char magic[8];
  std::uint32_t version;
  std::uint32_t record_bytes;
  std::uint64_t record_count;
  std::uint64_t reserved;
};
static_assert(sizeof(TraceHeader) == 32, "TraceHeader is part of the file format");

inline TraceHeader make_header(const char (&magic)[8], std::uint32_t record_bytes,
                               std::uint64_t record_count) {
  TraceHeader header{};
  std::memcpy(header.magic, magic, sizeof header.magic);
  header.version = kTraceFormatVersion;
  header.record_bytes = record_bytes;
  header.record_count = record_count;
  return header;
}

inline bool header_is(const TraceHeader& header, const char (&magic)[8]) {
  return std::memcmp(header.magic, magic, sizeof header.magic) == 0 &&
         header.version == kTraceFormatVersion;
}

// How the per-step instruction counts were measured (SysTick under QEMU -icount).
struct CostInfo {
  std::uint32_t icount_shift;          // QEMU -icount shift: one instruction = 2^shift ns
  std::uint32_t ns_per_systick;        // 40 on mps2-an386 (SysTick on the 25 MHz CPU clock)
  std::uint32_t resolution_insns;      // 1 if counts are exact, 40 at shift=0; 0: not valid
  std::uint32_t call_overhead_insns;   // measured with an empty kernel and subtracted
  std::uint32_t calibration_windows;   // empty-kernel windows run before step 0
  std::uint32_t overhead_spread_insns; // max - min over those windows (0 when exact)
  std::uint32_t reserved[2];
};
static_assert(sizeof(CostInfo) == 32, "CostInfo is part of the file format");

}  // namespace fuelpump::pil
