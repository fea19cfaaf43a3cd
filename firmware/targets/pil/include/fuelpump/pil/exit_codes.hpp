#pragma once
// Exit statuses of both PIL runners (host and target); the target runtime's own statuses
// (faults, 64 and up) are in fuelpump/targets/exit_status.h. tools/pil/run_pil prints
// the name of each.
namespace fuelpump::pil {

enum class PilExit : int {
  kOk = 0,
  kBadCommandLine = 2,
  kInputOpen = 3,
  kInputHeader = 4,       // not an "FPPILIN" file of this format version
  kRecordSize = 5,        // record_bytes differs from the kernel's input_bytes()
  kInputTruncated = 6,    // fewer records than the header says
  kOutputOpen = 7,
  kOutputWrite = 8,
  kIcountShift = 9,       // target: measured ns per instruction is not 2^shift
  kStepTooLong = 10,      // target: one step took a full SysTick period or more
  kRecordTooLarge = 11,   // input or output record larger than kMaxRecordBytes
};

constexpr int to_int(PilExit code) { return static_cast<int>(code); }

}  // namespace fuelpump::pil
