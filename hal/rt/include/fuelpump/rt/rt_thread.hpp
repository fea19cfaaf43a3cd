#pragma once
// Real-time setup of the calling thread, every part optional: CPU pinning,
// SCHED_FIFO, mlockall(MCL_CURRENT | MCL_FUTURE), stack prefault, timer slack,
// /dev/cpu_dma_latency held at 0 us. Without the privileges for the
// privileged parts (SCHED_FIFO, mlockall, the dma-latency request) it goes on
// without them, prints one line saying so, and returns privileged = false so
// every report can mark its figures.
//
// Call it from the thread that will run the loop, after starting any helper
// thread that must not inherit the pinning and the real-time policy.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

namespace fuelpump::rt {

struct RtThreadConfig {
  int cpu = -1;                          // pin to this CPU; -1: leave the affinity
  int priority = 0;                      // SCHED_FIFO priority (1..99); 0: stay SCHED_OTHER
  bool lock_memory = false;              // mlockall(MCL_CURRENT | MCL_FUTURE)
  std::size_t prefault_stack_bytes = 0;  // touch this much stack now (256 KiB is plenty for a loop)
  bool cpu_dma_latency_zero = false;     // keep the CPUs out of deep idle states (as cyclictest does)
  std::int64_t timer_slack_ns = 0;       // PR_SET_TIMERSLACK (SCHED_OTHER sleeps); 0: leave (kernel default 50 us)
  bool force_unprivileged = false;       // act as if every privileged part were refused (no such call is made)
  std::FILE* notice = stderr;            // the one-line notice; nullptr: silent
};

struct RtSetupResult {
  bool privileged = true;           // every privileged part that was asked for was granted
  bool forced_unprivileged = false;
  bool pinned = false;
  int cpu = -1;                     // the CPU pinned to, -1 if not
  bool fifo = false;                // the thread runs SCHED_FIFO
  int priority = 0;                 // its real-time priority (0 under SCHED_OTHER)
  bool memory_locked = false;
  std::size_t prefaulted_stack_bytes = 0;
  bool dma_latency_zero = false;
  std::int64_t timer_slack_ns = 0;  // as read back
  int fifo_errno = 0;               // 0, or why SCHED_FIFO was refused (EPERM without CAP_SYS_NICE / RLIMIT_RTPRIO)
  int mlock_errno = 0;              // 0, or why mlockall was refused or not tried
  int dma_errno = 0;
  int affinity_errno = 0;
  std::string notes;                // one human-readable line: what was refused and why

  const char* policy() const { return fifo ? "SCHED_FIFO" : "SCHED_OTHER"; }
};

RtSetupResult setup_realtime_thread(const RtThreadConfig& cfg);

// For a process's main thread from its command line (the HIL firmware and plant):
// pin to cpu (-1: no pin), SCHED_FIFO at priority (0: stay SCHED_OTHER), memory
// locked with FIFO; one stderr line "<program>: cpu N, SCHED_FIFO P" plus what was refused.
RtSetupResult setup_process_thread(const char* program, int cpu, int priority);

// "EPERM", "ENOMEM", ... (or the number) for reports.
std::string errno_name(int e);

}  // namespace fuelpump::rt
