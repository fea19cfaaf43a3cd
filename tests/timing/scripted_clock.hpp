#pragma once
// A clock the test scripts: sleeps wake at the deadline plus a scripted
// latency, steps take a scripted time. No wall-clock time is involved, so
// every count the loop reports is known exactly.
#include <cstdint>
#include <functional>

namespace fuelpump::rt::test {

struct ScriptedClock {
  std::int64_t t_ns = 1'000'000'000;                // "now"
  std::int64_t now_step_ns = 0;                     // added on every now_ns() (lets a spin end)
  std::function<std::int64_t(std::uint64_t)> wake_latency_ns = [](std::uint64_t) { return std::int64_t{0}; };
  std::uint64_t sleeps = 0;

  std::int64_t now_ns() {
    t_ns += now_step_ns;
    return t_ns;
  }
  void sleep_until_ns(std::int64_t deadline_ns) {
    t_ns = (deadline_ns > t_ns ? deadline_ns : t_ns) + wake_latency_ns(sleeps++);
  }
};

}  // namespace fuelpump::rt::test
