#include "fuelpump/rt/system_info.hpp"

#include <sys/utsname.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <string>

namespace fuelpump::rt {

namespace {
std::string first_line(const char* path) {
  std::ifstream f(path);
  std::string line;
  std::getline(f, line);
  return line;
}
}  // namespace

SystemInfo read_system_info() {
  SystemInfo s;
  utsname u{};
  if (uname(&u) == 0) {
    s.kernel_release = u.release;
    s.kernel_version = u.version;
    s.machine = u.machine;
  }
  {
    std::ifstream f("/proc/cpuinfo");
    std::string line;
    while (std::getline(f, line)) {
      if (line.rfind("model name", 0) == 0) {
        const std::size_t colon = line.find(':');
        if (colon != std::string::npos) {
          const std::size_t start = line.find_first_not_of(' ', colon + 1U);
          s.cpu_model = start == std::string::npos ? "" : line.substr(start);
        }
        break;
      }
    }
  }
  s.clocksource = first_line("/sys/devices/system/clocksource/clocksource0/current_clocksource");
  const long n = sysconf(_SC_NPROCESSORS_ONLN);
  s.online_cpus = n > 0 ? static_cast<int>(n) : 0;
  s.preempt_rt = first_line("/sys/kernel/realtime") == "1" || s.kernel_version.find("PREEMPT_RT") != std::string::npos;
  s.rt_runtime_us = std::strtol(first_line("/proc/sys/kernel/sched_rt_runtime_us").c_str(), nullptr, 10);
  s.rt_period_us = std::strtol(first_line("/proc/sys/kernel/sched_rt_period_us").c_str(), nullptr, 10);
  return s;
}

}  // namespace fuelpump::rt
