#include "fuelpump/rt/options.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <string>

#include "fuelpump/cli/cli.hpp"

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
  errno = 0;
  v = std::strtoll(s.c_str(), &end, 10);
  return end != nullptr && *end == '\0' && errno != ERANGE;  // ERANGE: saturated, not the number typed
}

namespace {

constexpr double kMaxDurationS = 7.0 * 86400.0;
constexpr double kMaxLoopTimeUs = 1e6;
constexpr std::int64_t kMaxTimerSlackNs = 10'000'000;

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

void add_loop_options(CLI::App& app, LoopOptions& out) {
  namespace cli = fuelpump::cli;
  // A duration with its unit, turned into seconds before CLI11 converts it.
  const CLI::Validator duration(
      [](std::string& text) -> std::string {
        double v = 0.0;
        if (!parse_duration_s(text, v)) return "'" + text + "' is not a positive duration (10, 10s, 500ms, 2min)";
        if (v > kMaxDurationS) return "'" + text + "' is longer than a week";
        text = CLI::detail::to_string(v);
        return std::string();
      },
      "DURATION (10, 10s, 500ms, 2min)", "DURATION");
  app.add_option("--duration", out.duration_s, "run length: 10, 10s, 500ms, 2min (default 10 s)")
      ->transform(duration);
  app.add_option("--rate-hz", out.rate_hz, "loop rate (default 20000)")->check(cli::finite_range(1.0, 1e6));
  app.add_option("--cpu", out.cpu, "pin to CPU N; -1 or none: not pinned (default 1)")
      ->transform(CLI::Transformer({{"none", "-1"}}))
      ->check(CLI::Range(-1, 4095));
  app.add_option("--priority", out.priority, "SCHED_FIFO priority 1..99; 0: SCHED_OTHER (default 80)")
      ->check(CLI::Range(0, 99));
  // Times in us up to one second: beyond, the loop is no longer a control loop (and
  // 1e300 us would not fit the driver's int64 nanoseconds).
  app.add_option("--hybrid-spin-us", out.hybrid_spin_us, "sleep to deadline - U, then spin (default 0: plain sleep)")
      ->check(cli::finite_range(0.0, kMaxLoopTimeUs));
  app.add_option("--deadline-threshold-us", out.deadline_threshold_us,
                 "a wake-up later than U is a miss (default: half the period)")
      ->check(cli::finite_range(0.0, kMaxLoopTimeUs));
  app.add_option("--slow-budget-us", out.slow_budget_us,
                 "slow cycle must end within U of its start (default: one period)")
      ->check(cli::finite_range(0.0, kMaxLoopTimeUs));
  app.add_option("--prefault-kib", out.prefault_kib, "stack to prefault (default 256; 0: off)")
      ->check(CLI::Range(std::size_t{0}, std::size_t{65536}));
  app.add_option("--timer-slack-ns", out.timer_slack_ns,
                 "timer slack of the loop thread, at most 10 ms (default 1; 0: kernel default)")
      ->check(CLI::Range(std::int64_t{0}, kMaxTimerSlackNs));
  app.add_flag_callback("--no-mlock", [&out] { out.lock_memory = false; }, "do not mlockall");
  app.add_flag_callback("--no-dma-latency", [&out] { out.dma_latency_zero = false; },
                        "do not hold /dev/cpu_dma_latency at 0");
  app.add_flag_callback("--unprivileged", [&out] { out.force_unprivileged = true; },
                        "take the no-privilege path even when privileged");
}

std::string loop_options_error(const LoopOptions& o) {
  const PeriodicConfig c = o.periodic();
  if (c.periods == 0) return "--duration is shorter than one period";
  if (c.spin_margin_ns >= c.period_ns) return "--hybrid-spin-us must be shorter than the period";
  return std::string();
}

bool parse_loop_options(int argc, const char* const* argv, LoopOptions& out, std::vector<std::string>& rest,
                        std::string& error) {
  CLI::App app{"loop options", argc > 0 ? argv[0] : "prog"};
  app.allow_extras();
  app.set_help_flag();  // --help is the caller's
  LoopOptions parsed = out;
  add_loop_options(app, parsed);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    error = e.what();
    return false;
  }
  error = loop_options_error(parsed);
  if (!error.empty()) return false;
  out = parsed;
  rest = app.remaining();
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
