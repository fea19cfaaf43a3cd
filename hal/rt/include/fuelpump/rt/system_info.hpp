#pragma once
// What a timing report says about the machine it was taken on.
#include <string>

namespace fuelpump::rt {

struct SystemInfo {
  std::string kernel_release;  // uname -r
  std::string kernel_version;  // uname -v (says PREEMPT_RT / PREEMPT_DYNAMIC)
  std::string machine;         // uname -m
  std::string cpu_model;       // first "model name" of /proc/cpuinfo
  std::string clocksource;     // current clocksource (tsc, kvm-clock, ...)
  int online_cpus = 0;
  bool preempt_rt = false;     // /sys/kernel/realtime, or PREEMPT_RT in uname -v
  // RT throttling: SCHED_FIFO tasks get at most runtime of every period (the
  // kernel's default 950 ms of 1 s); -1 runtime: off; 0: unknown
  long rt_runtime_us = 0;
  long rt_period_us = 0;
};

SystemInfo read_system_info();

}  // namespace fuelpump::rt
