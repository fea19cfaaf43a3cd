#pragma once
// The loop's time base: CLOCK_MONOTONIC in integer nanoseconds, absolute sleeps.
// clock_gettime(CLOCK_MONOTONIC) is served by the vDSO on x86-64 and arm64
// (no system call) when the clocksource supports it (tsc, kvm-clock, arch_sys_counter).
#include <cerrno>
#include <cstdint>
#include <ctime>

namespace fuelpump::rt {

inline constexpr std::int64_t kNsPerUs = 1'000;
inline constexpr std::int64_t kNsPerS = 1'000'000'000;

inline std::int64_t monotonic_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * kNsPerS + static_cast<std::int64_t>(ts.tv_nsec);
}

inline timespec to_timespec(std::int64_t t_ns) noexcept {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t_ns / kNsPerS);
  ts.tv_nsec = static_cast<long>(t_ns % kNsPerS);
  return ts;
}

// Sleep until an absolute CLOCK_MONOTONIC time; a signal does not shorten the
// wait (EINTR resumes the same absolute deadline, so nothing drifts).
inline void sleep_until_ns(std::int64_t t_ns) noexcept {
  const timespec ts = to_timespec(t_ns);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

// Tells the core a spin-wait is going on (lower power, yields the sibling hyperthread).
inline void cpu_relax() noexcept {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#elif defined(__aarch64__)
  asm volatile("yield" ::: "memory");
#endif
}

// The real clock for run_periodic(). Tests substitute a scripted clock with
// the same two members.
struct MonotonicClock {
  std::int64_t now_ns() const noexcept { return monotonic_ns(); }
  void sleep_until_ns(std::int64_t t_ns) const noexcept { fuelpump::rt::sleep_until_ns(t_ns); }
};

}  // namespace fuelpump::rt
