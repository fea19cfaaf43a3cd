#pragma once
// The periodic driver: one step per period on an absolute grid,
//   planned_k = t0 + k * period   (t0: start + start_delay; never re-based, so nothing drifts)
// woken by clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME), or in hybrid mode
// by a sleep to planned_k - spin_margin and a spin on the clock for the rest.
//
// Overrun policy: a step that ends after the next planned start makes the loop
// skip every grid point already passed; the next cycle starts on the first
// grid point at or after the step's end. Skipped periods are counted (and the
// step sees the grid index, so a model can advance by the time really elapsed).
// Invariant: periods == cycles + skipped_periods.
//
// Per executed cycle, with no allocation, I/O or system call besides the sleep
// (clock reads go through the vDSO): wake-up latency (actual - planned start),
// execution time (all cycles, and split by whether the step ran its slow part),
// the actual period between consecutive starts, and the miss counters below.
// A deadline miss is a cycle that started later than deadline_threshold_ns
// after its planned start (late start), or ended after its period's end, i.e.
// after the next planned start (late end). A slow overrun is a cycle carrying
// the slow step (the step sets StepContext::slow) that ended more than
// slow_budget_ns after its planned start, or that delayed the next fast start.
#include <cstdint>

#include "fuelpump/rt/clock.hpp"
#include "fuelpump/rt/histogram.hpp"
#include "fuelpump/rt/spsc_ring.hpp"

namespace fuelpump::rt {

// Flags of a LoopEvent.
enum LoopEventFlag : std::uint8_t {
  kEventLateStart = 1U << 0,
  kEventLateEnd = 1U << 1,
  kEventSkipped = 1U << 2,     // grid points were skipped after this cycle
  kEventSlowOverrun = 1U << 3,
};

// One record per cycle that missed something, pushed (never blocking) by the
// loop for a non-real-time thread to drain.
struct LoopEvent {
  std::uint64_t cycle;          // grid index
  std::int64_t latency_ns;
  std::int64_t exec_ns;
  std::uint32_t skipped_after;  // grid points skipped after this cycle
  std::uint8_t flags;           // LoopEventFlag bits
};
using EventRing = SpscRing<LoopEvent, 1024>;

struct PeriodicConfig {
  std::int64_t period_ns = 50'000;           // 20 kHz
  std::uint64_t periods = 200'000;           // length of the run, in grid points (10 s)
  std::int64_t spin_margin_ns = 0;           // > 0: hybrid (sleep to planned - margin, spin the rest)
  std::int64_t deadline_threshold_ns = 0;    // late start above this; 0: half the period
  std::int64_t slow_budget_ns = 0;           // slow cycle done within this of its planned start; 0: one period
  std::int64_t start_delay_ns = 1'000'000;   // t0 = now + this
  EventRing* events = nullptr;               // optional; drained by the caller's non-RT thread

  bool hybrid() const noexcept { return spin_margin_ns > 0; }
  std::int64_t threshold_ns() const noexcept { return deadline_threshold_ns > 0 ? deadline_threshold_ns : period_ns / 2; }
  std::int64_t slow_budget() const noexcept { return slow_budget_ns > 0 ? slow_budget_ns : period_ns; }
};

// What the step sees and tells back.
struct StepContext {
  std::uint64_t cycle;        // grid index of this period (skipped periods included)
  std::uint64_t executed;     // steps run before this one
  std::int64_t planned_ns;    // planned start on the grid
  std::int64_t wake_ns;       // actual start
  std::int64_t period_ns;
  bool slow;                  // out: this step ran its slow part
  bool stop;                  // out: end the run after this step
};

struct LoopStats {
  Histogram latency;     // wake - planned, every cycle
  Histogram exec;        // step execution time, every cycle
  Histogram exec_fast;   // cycles without the slow part
  Histogram exec_slow;   // cycles with the slow part (fast + slow together)
  Histogram period;      // start-to-start between consecutive cycles (a skip shows as >= 2 periods)
  std::uint64_t periods = 0;           // grid points elapsed
  std::uint64_t cycles = 0;            // steps executed
  std::uint64_t skipped_periods = 0;   // grid points passed without a step
  std::uint64_t late_starts = 0;       // latency > threshold
  std::uint64_t late_ends = 0;         // end > next planned start
  std::uint64_t deadline_misses = 0;   // cycles with a late start or a late end
  std::uint64_t slow_cycles = 0;
  std::uint64_t slow_over_budget = 0;  // slow cycle ended later than planned + slow budget
  std::uint64_t slow_delayed_fast = 0; // slow cycle ended after the next planned start
  std::uint64_t slow_overruns = 0;     // either of the two
  std::uint64_t spin_missed = 0;       // hybrid: the sleep already returned past the planned start
  std::int64_t spin_total_ns = 0;      // hybrid: CPU time spent spinning
  std::uint64_t max_latency_cycle = 0;
  std::uint64_t max_exec_cycle = 0;
  std::int64_t first_planned_ns = 0;   // t0
  std::int64_t end_ns = 0;             // end of the last step

  // Cycles that missed, plus periods without a step, per million grid points.
  double misses_per_million() const noexcept {
    return periods == 0 ? 0.0
                        : static_cast<double>(deadline_misses + skipped_periods) * 1e6 / static_cast<double>(periods);
  }
};

// The loop on any clock with now_ns() and sleep_until_ns(t) (tests script one).
// `stats` is reset at start; `step` is called as step(StepContext&).
template <typename Clock, typename StepFn>
void run_periodic_with_clock(Clock& clock, const PeriodicConfig& cfg, LoopStats& stats, StepFn&& step) {
  LoopStats& st = stats;
  st = LoopStats{};
  const std::int64_t period = cfg.period_ns;
  const std::int64_t threshold = cfg.threshold_ns();
  const std::int64_t slow_budget = cfg.slow_budget();
  const bool hybrid = cfg.hybrid();
  const std::int64_t t0 = clock.now_ns() + cfg.start_delay_ns;
  st.first_planned_ns = t0;
  std::int64_t prev_wake = 0;
  std::int64_t max_latency = -1;
  std::int64_t max_exec = -1;
  std::uint64_t k = 0;
  while (k < cfg.periods) {
    const std::int64_t planned = t0 + static_cast<std::int64_t>(k) * period;
    std::int64_t wake = 0;
    if (hybrid) {
      clock.sleep_until_ns(planned - cfg.spin_margin_ns);
      const std::int64_t woke = clock.now_ns();
      wake = woke;
      if (woke >= planned) {
        ++st.spin_missed;
      } else {
        while ((wake = clock.now_ns()) < planned) cpu_relax();
        st.spin_total_ns += wake - woke;
      }
    } else {
      clock.sleep_until_ns(planned);
      wake = clock.now_ns();
    }

    StepContext ctx{k, st.cycles, planned, wake, period, false, false};
    step(ctx);
    const std::int64_t end = clock.now_ns();

    const std::int64_t latency = wake - planned;
    const std::int64_t exec = end - wake;
    const std::int64_t next_planned = planned + period;
    st.latency.record(latency);
    st.exec.record(exec);
    if (st.cycles > 0) st.period.record(wake - prev_wake);
    prev_wake = wake;
    if (latency > max_latency) {
      max_latency = latency;
      st.max_latency_cycle = k;
    }
    if (exec > max_exec) {
      max_exec = exec;
      st.max_exec_cycle = k;
    }

    std::uint8_t flags = 0;
    if (latency > threshold) {
      ++st.late_starts;
      flags |= kEventLateStart;
    }
    if (end > next_planned) {
      ++st.late_ends;
      flags |= kEventLateEnd;
    }
    if (flags != 0) ++st.deadline_misses;
    if (ctx.slow) {
      ++st.slow_cycles;
      st.exec_slow.record(exec);
      const bool over_budget = end - planned > slow_budget;
      const bool delayed = end > next_planned;
      st.slow_over_budget += over_budget ? 1U : 0U;
      st.slow_delayed_fast += delayed ? 1U : 0U;
      if (over_budget || delayed) {
        ++st.slow_overruns;
        flags |= kEventSlowOverrun;
      }
    } else {
      st.exec_fast.record(exec);
    }
    ++st.cycles;
    st.end_ns = end;

    // next cycle: the first grid point at or after the end of this step
    std::uint64_t next = k + 1U;
    if (!ctx.stop && end > next_planned) {
      next = static_cast<std::uint64_t>((end - t0 + period - 1) / period);
      if (next > cfg.periods) next = cfg.periods;
    }
    const std::uint64_t skipped = next - (k + 1U);
    st.skipped_periods += skipped;
    if (skipped > 0) flags |= kEventSkipped;
    if (flags != 0 && cfg.events != nullptr) {
      const LoopEvent ev{k, latency, exec, static_cast<std::uint32_t>(skipped > 0xFFFF'FFFFU ? 0xFFFF'FFFFU : skipped),
                         flags};
      (void)cfg.events->try_push(ev);
    }
    k = next;
    if (ctx.stop) break;
  }
  st.periods = k;
}

template <typename StepFn>
void run_periodic(const PeriodicConfig& cfg, LoopStats& stats, StepFn&& step) {
  MonotonicClock clock;
  run_periodic_with_clock(clock, cfg, stats, step);
}

// Convenience form; the stats (about 12 KiB) live in the caller's frame.
template <typename StepFn>
LoopStats run_periodic(const PeriodicConfig& cfg, StepFn&& step) {
  LoopStats stats;
  run_periodic(cfg, stats, step);
  return stats;
}

}  // namespace fuelpump::rt
