#include "fuelpump/rt/options.hpp"

#include <cmath>
#include <cstdlib>
#include <string>

namespace fuelpump::rt {

bool parse_double(const std::string& s, double& v) {
  if (s.empty()) return false;
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return end != nullptr && *end == '\0' && std::isfinite(v);
}

bool parse_int(const std::string& s, long long& v) {
  if (s.empty()) return false;
  char* end = nullptr;
  v = std::strtoll(s.c_str(), &end, 10);
  return end != nullptr && *end == '\0';
}

namespace {

// "10", "10s", "500ms", "250us", "2min" -> seconds
bool parse_duration_s(const std::string& s, double& v) {
  struct Suffix {
    const char* text;
    double scale;
  };
  static const Suffix kSuffixes[] = {{"min", 60.0}, {"ms", 1e-3}, {"us", 1e-6}, {"s", 1.0}};
  for (const Suffix& x : kSuffixes) {
    const std::string suf = x.text;
    if (s.size() > suf.size() && s.compare(s.size() - suf.size(), suf.size(), suf) == 0) {
      if (!parse_double(s.substr(0, s.size() - suf.size()), v)) return false;
      v *= x.scale;
      return v > 0.0;
    }
  }
  return parse_double(s, v) && v > 0.0;
}

}  // namespace

std::int64_t LoopOptions::period_ns() const { return static_cast<std::int64_t>(std::llround(1e9 / rate_hz)); }

PeriodicConfig LoopOptions::periodic() const {
  PeriodicConfig c;
  c.period_ns = period_ns();
  c.periods = static_cast<std::uint64_t>(std::llround(duration_s * 1e9 / static_cast<double>(c.period_ns)));
  c.spin_margin_ns = static_cast<std::int64_t>(std::llround(hybrid_spin_us * 1e3));
  c.deadline_threshold_ns = static_cast<std::int64_t>(std::llround(deadline_threshold_us * 1e3));
  c.slow_budget_ns = static_cast<std::int64_t>(std::llround(slow_budget_us * 1e3));
  return c;
}

RtThreadConfig LoopOptions::thread() const {
  RtThreadConfig t;
  t.cpu = cpu;
  t.priority = priority;
  t.lock_memory = lock_memory;
  t.prefault_stack_bytes = prefault_kib * 1024U;
  t.cpu_dma_latency_zero = dma_latency_zero;
  t.timer_slack_ns = timer_slack_ns;
  t.force_unprivileged = force_unprivileged;
  return t;
}

bool parse_loop_options(int argc, const char* const* argv, LoopOptions& out, std::vector<std::string>& rest,
                        std::string& error) {
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    std::string value;
    bool has_inline = false;
    const std::size_t eq = arg.find('=');
    if (arg.rfind("--", 0) == 0 && eq != std::string::npos) {
      value = arg.substr(eq + 1U);
      arg = arg.substr(0, eq);
      has_inline = true;
    }
    auto take = [&](std::string& v) {
      if (has_inline) {
        v = value;
        return true;
      }
      if (i + 1 >= argc) {
        error = arg + " needs a value";
        return false;
      }
      v = argv[++i];
      return true;
    };
    auto bad = [&](const std::string& v, const char* what) {
      error = arg + ": '" + v + "' is not " + what;
      return false;
    };
    std::string v;
    double d = 0.0;
    long long n = 0;
    if (arg == "--duration") {
      if (!take(v)) return false;
      if (!parse_duration_s(v, d)) return bad(v, "a positive duration (10, 10s, 500ms, 2min)");
      out.duration_s = d;
    } else if (arg == "--rate-hz") {
      if (!take(v)) return false;
      if (!parse_double(v, d) || d <= 0.0 || d > 1e6) return bad(v, "a rate in (0, 1e6] Hz");
      out.rate_hz = d;
    } else if (arg == "--cpu") {
      if (!take(v)) return false;
      if (v == "none") {
        out.cpu = -1;
      } else if (parse_int(v, n) && n >= -1 && n < 4096) {
        out.cpu = static_cast<int>(n);
      } else {
        return bad(v, "a CPU index, -1 or none");
      }
    } else if (arg == "--priority") {
      if (!take(v)) return false;
      if (!parse_int(v, n) || n < 0 || n > 99) return bad(v, "a priority in 0..99 (0: SCHED_OTHER)");
      out.priority = static_cast<int>(n);
    } else if (arg == "--hybrid-spin-us") {
      if (!take(v)) return false;
      if (!parse_double(v, d) || d < 0.0) return bad(v, "a non-negative time in us");
      out.hybrid_spin_us = d;
    } else if (arg == "--deadline-threshold-us") {
      if (!take(v)) return false;
      if (!parse_double(v, d) || d < 0.0) return bad(v, "a non-negative time in us");
      out.deadline_threshold_us = d;
    } else if (arg == "--slow-budget-us") {
      if (!take(v)) return false;
      if (!parse_double(v, d) || d < 0.0) return bad(v, "a non-negative time in us");
      out.slow_budget_us = d;
    } else if (arg == "--prefault-kib") {
      if (!take(v)) return false;
      if (!parse_int(v, n) || n < 0 || n > 65536) return bad(v, "a size in 0..65536 KiB");
      out.prefault_kib = static_cast<std::size_t>(n);
    } else if (arg == "--timer-slack-ns") {
      if (!take(v)) return false;
      if (!parse_int(v, n) || n < 0) return bad(v, "a non-negative number of ns");
      out.timer_slack_ns = n;
    } else if (arg == "--no-mlock" && !has_inline) {
      out.lock_memory = false;
    } else if (arg == "--no-dma-latency" && !has_inline) {
      out.dma_latency_zero = false;
    } else if (arg == "--unprivileged" && !has_inline) {
      out.force_unprivileged = true;
    } else {
      rest.push_back(argv[i]);
    }
  }
  const PeriodicConfig c = out.periodic();
  if (c.periods == 0) {
    error = "--duration is shorter than one period";
    return false;
  }
  if (c.spin_margin_ns >= c.period_ns) {
    error = "--hybrid-spin-us must be shorter than the period";
    return false;
  }
  return true;
}

const char* loop_options_help() {
  return "  --duration D               run length: 10, 10s, 500ms, 2min (default 10 s)\n"
         "  --rate-hz F                loop rate (default 20000)\n"
         "  --cpu N                    pin to CPU N; -1 or none: not pinned (default 1)\n"
         "  --priority P               SCHED_FIFO priority 1..99; 0: SCHED_OTHER (default 80)\n"
         "  --hybrid-spin-us U         sleep to deadline - U, then spin (default 0: plain sleep)\n"
         "  --deadline-threshold-us U  a wake-up later than U is a miss (default: half the period)\n"
         "  --slow-budget-us U         slow cycle must end within U of its start (default: one period)\n"
         "  --prefault-kib K           stack to prefault (default 256; 0: off)\n"
         "  --timer-slack-ns N         timer slack of the loop thread (default 1; 0: kernel default)\n"
         "  --no-mlock                 do not mlockall\n"
         "  --no-dma-latency           do not hold /dev/cpu_dma_latency at 0\n"
         "  --unprivileged             take the no-privilege path even when privileged\n";
}

}  // namespace fuelpump::rt
