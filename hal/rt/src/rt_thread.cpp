#include "fuelpump/rt/rt_thread.hpp"

#include <fcntl.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>

namespace fuelpump::rt {

namespace {

constexpr std::size_t kPageBytes = 4096;  // smallest page on the hosts we run on
constexpr int kCapIpcLock = 14;           // linux/capability.h

// Effective capability bit from /proc/self/status (no libcap dependency).
bool has_effective_capability(int bit) {
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line)) {
    if (line.rfind("CapEff:", 0) == 0) {
      const unsigned long long caps = std::strtoull(line.c_str() + 7, nullptr, 16);
      return ((caps >> bit) & 1ULL) != 0;
    }
  }
  return false;
}

// Touch the stack the loop will use, so its pages are present (and locked
// under MCL_FUTURE) before the first cycle.
__attribute__((noinline)) void prefault_stack(std::size_t bytes) {
  volatile unsigned char* p = static_cast<volatile unsigned char*>(__builtin_alloca(bytes));
  for (std::size_t i = 0; i < bytes; i += kPageBytes) p[i] = 0;
  p[bytes - 1U] = 0;
}

void append_note(std::string& notes, const std::string& s) {
  if (!notes.empty()) notes += "; ";
  notes += s;
}

// The request is held as long as the file stays open: for the process's life.
int g_dma_latency_fd = -1;

}  // namespace

std::string errno_name(int e) {
  switch (e) {
    case 0: return "0";
    case EPERM: return "EPERM";
    case EACCES: return "EACCES";
    case ENOMEM: return "ENOMEM";
    case EAGAIN: return "EAGAIN";
    case EINVAL: return "EINVAL";
    case ENOENT: return "ENOENT";
    case ESRCH: return "ESRCH";
    default: return "errno " + std::to_string(e);
  }
}

RtSetupResult setup_realtime_thread(const RtThreadConfig& cfg) {
  RtSetupResult r;
  r.forced_unprivileged = cfg.force_unprivileged;
  const char* forced = "refused (forced: no-privilege mode)";

  if (cfg.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    if (cfg.cpu < CPU_SETSIZE) CPU_SET(static_cast<std::size_t>(cfg.cpu), &set);
    const int rc = cfg.cpu < CPU_SETSIZE ? pthread_setaffinity_np(pthread_self(), sizeof(set), &set) : EINVAL;
    if (rc == 0) {
      r.pinned = true;
      r.cpu = cfg.cpu;
    } else {
      r.affinity_errno = rc;
      append_note(r.notes, "pinning to CPU " + std::to_string(cfg.cpu) + " failed (" + errno_name(rc) + ")");
    }
  }

  if (cfg.priority > 0) {
    if (cfg.force_unprivileged) {
      r.fifo_errno = EPERM;
      r.privileged = false;
      append_note(r.notes, std::string("SCHED_FIFO ") + forced);
    } else {
      const int lo = sched_get_priority_min(SCHED_FIFO);
      const int hi = sched_get_priority_max(SCHED_FIFO);
      sched_param sp{};
      sp.sched_priority = cfg.priority;
      const int rc = (cfg.priority < lo || cfg.priority > hi) ? EINVAL
                                                              : pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
      if (rc == 0) {
        r.fifo = true;
        r.priority = cfg.priority;
      } else {
        r.fifo_errno = rc;
        r.privileged = false;
        append_note(r.notes, "SCHED_FIFO " + std::to_string(cfg.priority) + " refused (" + errno_name(rc) + ")");
      }
    }
  }

  if (cfg.lock_memory) {
    rlimit lim{};
    getrlimit(RLIMIT_MEMLOCK, &lim);
    const bool unlimited = lim.rlim_cur == RLIM_INFINITY || has_effective_capability(kCapIpcLock);
    if (cfg.force_unprivileged) {
      r.mlock_errno = EPERM;
      r.privileged = false;
      append_note(r.notes, std::string("mlockall ") + forced);
    } else if (!unlimited) {
      // Within a finite RLIMIT_MEMLOCK, MCL_FUTURE would make later allocations
      // fail once the limit is reached: not tried.
      r.mlock_errno = EPERM;
      r.privileged = false;
      append_note(r.notes, "mlockall not tried (no CAP_IPC_LOCK, RLIMIT_MEMLOCK " +
                               std::to_string(lim.rlim_cur / 1024U) + " KiB)");
    } else if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      r.memory_locked = true;
    } else {
      r.mlock_errno = errno;
      r.privileged = false;
      append_note(r.notes, "mlockall refused (" + errno_name(r.mlock_errno) + ")");
    }
  }

  if (cfg.cpu_dma_latency_zero) {
    if (cfg.force_unprivileged) {
      r.dma_errno = EPERM;
      r.privileged = false;
      append_note(r.notes, std::string("/dev/cpu_dma_latency ") + forced);
    } else {
      if (g_dma_latency_fd < 0) {
        const int fd = open("/dev/cpu_dma_latency", O_WRONLY | O_CLOEXEC);
        if (fd >= 0) {
          const std::int32_t zero_us = 0;
          if (write(fd, &zero_us, sizeof(zero_us)) == static_cast<ssize_t>(sizeof(zero_us))) {
            g_dma_latency_fd = fd;
          } else {
            r.dma_errno = errno;
            close(fd);
          }
        } else {
          r.dma_errno = errno;
        }
      }
      r.dma_latency_zero = g_dma_latency_fd >= 0;
      if (!r.dma_latency_zero) {
        r.privileged = false;
        append_note(r.notes, "/dev/cpu_dma_latency refused (" + errno_name(r.dma_errno) + ")");
      }
    }
  }

  if (cfg.timer_slack_ns > 0) {
    prctl(PR_SET_TIMERSLACK, static_cast<unsigned long>(cfg.timer_slack_ns), 0UL, 0UL, 0UL);
  }
  const int slack = prctl(PR_GET_TIMERSLACK, 0UL, 0UL, 0UL, 0UL);
  r.timer_slack_ns = slack < 0 ? 0 : slack;

  if (cfg.prefault_stack_bytes > 0) {
    prefault_stack(cfg.prefault_stack_bytes);
    r.prefaulted_stack_bytes = cfg.prefault_stack_bytes;
  }

  if (!r.notes.empty() && cfg.notice != nullptr) {
    if (r.privileged) {
      std::fprintf(cfg.notice, "fuelpump-rt: %s\n", r.notes.c_str());
    } else {
      std::fprintf(cfg.notice,
                   "fuelpump-rt: running without real-time privileges (%s); figures are reported with "
                   "privileged=false\n",
                   r.notes.c_str());
    }
    std::fflush(cfg.notice);
  }
  return r;
}

RtSetupResult setup_process_thread(const char* program, int cpu, int priority) {
  RtThreadConfig rc;
  rc.cpu = cpu;
  rc.priority = priority;
  rc.lock_memory = priority > 0;
  const RtSetupResult r = setup_realtime_thread(rc);
  std::fprintf(stderr, "%s: cpu %d, %s %d%s%s\n", program, r.cpu, r.fifo ? "SCHED_FIFO" : "SCHED_OTHER", r.priority,
               r.privileged ? "" : ", without privileges: ", r.notes.c_str());
  return r;
}

}  // namespace fuelpump::rt
