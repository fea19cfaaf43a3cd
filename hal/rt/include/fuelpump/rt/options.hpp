#pragma once
// The command-line options every real-time loop of ours shares (fuelpump-rtloop,
// later the HIL firmware process), and their mapping to the thread setup and
// the periodic driver.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "fuelpump/rt/periodic.hpp"
#include "fuelpump/rt/rt_thread.hpp"

namespace fuelpump::rt {

struct LoopOptions {
  double duration_s = 10.0;            // --duration (10, 10s, 500ms, 2min)
  double rate_hz = 20'000.0;           // --rate-hz
  int cpu = 1;                         // --cpu; -1 or "none": not pinned
  int priority = 80;                   // --priority; 0: SCHED_OTHER
  double hybrid_spin_us = 0.0;         // --hybrid-spin-us; 0: plain absolute sleep
  double deadline_threshold_us = 0.0;  // --deadline-threshold-us; 0: half the period
  double slow_budget_us = 0.0;         // --slow-budget-us; 0: one period
  std::size_t prefault_kib = 256;      // --prefault-kib; 0: off
  bool lock_memory = true;             // --no-mlock turns it off
  bool dma_latency_zero = true;        // --no-dma-latency turns it off
  std::int64_t timer_slack_ns = 1;     // --timer-slack-ns; 0: leave the kernel's 50 us
  bool force_unprivileged = false;     // --unprivileged: the no-privilege path, even as root

  std::int64_t period_ns() const;
  PeriodicConfig periodic() const;     // events: none (set it yourself)
  RtThreadConfig thread() const;
};

// Adds the options above to a program's parser (fuelpump/cli/cli.hpp), typed and
// range-checked, writing into `out`. After a successful parse, call
// loop_options_error() for what one option alone cannot check.
void add_loop_options(CLI::App& app, LoopOptions& out);

// Empty if the options fit together (at least one period, spin shorter than a
// period), else the error naming the option.
std::string loop_options_error(const LoopOptions& o);

// The same options on a parser of their own: takes them out of argv[1..argc);
// every other argument is kept in `rest`, in order, for the caller. False, with
// `error` set, on a bad value.
bool parse_loop_options(int argc, const char* const* argv, LoopOptions& out, std::vector<std::string>& rest,
                        std::string& error);

// Strict numbers for command lines: the whole string must be the number (a
// finite double / a base-10 integer that fits); false otherwise, so a typo is an
// error, never a silent 0 as with atof/atoi. New code: use add_option() with the
// house parser instead; these stay for the programs not yet moved to it.
bool parse_double(const std::string& s, double& v);
bool parse_int(const std::string& s, long long& v);

// Help text of the options above, one per line (the parser of add_loop_options
// prints its own in --help).
const char* loop_options_help();

}  // namespace fuelpump::rt
