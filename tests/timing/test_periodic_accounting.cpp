// The periodic driver's bookkeeping on a scripted clock: every count known exactly.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "fuelpump/rt/periodic.hpp"
#include "scripted_clock.hpp"

namespace rt = fuelpump::rt;
using rt::test::ScriptedClock;

namespace {
constexpr std::int64_t kPeriod = 50'000;

rt::PeriodicConfig config(std::uint64_t periods) {
  rt::PeriodicConfig c;
  c.period_ns = kPeriod;
  c.periods = periods;
  c.start_delay_ns = 0;
  return c;
}

struct Seen {
  std::uint64_t cycle;
  std::int64_t planned_ns;
  std::int64_t wake_ns;
};
}  // namespace

TEST(PeriodicAccounting, EveryPeriodCountedExactlyOnce) {
  ScriptedClock clock;
  // a latency of 0..1.9 periods: some wake-ups land past the next planned start
  clock.wake_latency_ns = [](std::uint64_t i) { return static_cast<std::int64_t>((i * 7919U) % 95U) * 1'000; };
  const rt::PeriodicConfig cfg = config(10'000);
  rt::LoopStats st;
  std::vector<Seen> seen;
  seen.reserve(cfg.periods);
  rt::run_periodic_with_clock(clock, cfg, st, [&](rt::StepContext& c) {
    seen.push_back({c.cycle, c.planned_ns, c.wake_ns});
    clock.t_ns += 3'000;  // the step takes 3 us
    c.slow = c.cycle % 10U == 9U;
  });
  EXPECT_EQ(st.periods, cfg.periods);
  EXPECT_EQ(st.cycles + st.skipped_periods, st.periods);
  EXPECT_GT(st.skipped_periods, 0U);
  EXPECT_EQ(st.cycles, seen.size());
  EXPECT_EQ(st.latency.total(), st.cycles);
  EXPECT_EQ(st.exec.total(), st.cycles);
  EXPECT_EQ(st.exec_fast.total() + st.exec_slow.total(), st.cycles);
  EXPECT_EQ(st.exec_slow.total(), st.slow_cycles);
  EXPECT_EQ(st.period.total(), st.cycles - 1U);
  for (std::size_t i = 0; i < seen.size(); ++i) {
    // absolute grid, no drift, no cycle twice
    EXPECT_EQ(seen[i].planned_ns, st.first_planned_ns + static_cast<std::int64_t>(seen[i].cycle) * kPeriod);
    if (i > 0) {
      EXPECT_GT(seen[i].cycle, seen[i - 1U].cycle);
    }
  }
}

TEST(PeriodicAccounting, LateStartAboveHalfThePeriodIsAMiss) {
  ScriptedClock clock;
  clock.wake_latency_ns = [](std::uint64_t i) { return i == 3 ? std::int64_t{30'000} : std::int64_t{20'000}; };
  rt::LoopStats st;
  rt::run_periodic_with_clock(clock, config(10), st, [&](rt::StepContext&) { clock.t_ns += 1'000; });
  EXPECT_EQ(st.late_starts, 1U);
  EXPECT_EQ(st.late_ends, 0U);
  EXPECT_EQ(st.deadline_misses, 1U);
  EXPECT_EQ(st.skipped_periods, 0U);
  EXPECT_EQ(st.latency.max_ns(), 30'000);
  EXPECT_EQ(st.max_latency_cycle, 3U);
}

TEST(PeriodicAccounting, ThresholdIsConfigurable) {
  ScriptedClock clock;
  clock.wake_latency_ns = [](std::uint64_t) { return std::int64_t{20'000}; };
  rt::PeriodicConfig cfg = config(10);
  cfg.deadline_threshold_ns = 10'000;
  rt::LoopStats st;
  rt::run_periodic_with_clock(clock, cfg, st, [&](rt::StepContext&) {});
  EXPECT_EQ(st.late_starts, 10U);
  EXPECT_EQ(st.deadline_misses, 10U);
}

TEST(PeriodicAccounting, SlowStepIsAMissAndTheGridHolds) {
  ScriptedClock clock;
  std::vector<Seen> seen;
  rt::LoopStats st;
  rt::run_periodic_with_clock(clock, config(20), st, [&](rt::StepContext& c) {
    seen.push_back({c.cycle, c.planned_ns, c.wake_ns});
    clock.t_ns += c.cycle == 5 ? 5 * kPeriod / 2 : 1'000;  // cycle 5 takes 2.5 periods
  });
  EXPECT_EQ(st.late_ends, 1U);
  EXPECT_EQ(st.deadline_misses, 1U);
  EXPECT_EQ(st.skipped_periods, 2U);  // grid points 6 and 7 passed during the step
  EXPECT_EQ(st.cycles, 18U);
  EXPECT_EQ(st.periods, 20U);
  ASSERT_EQ(seen[6].cycle, 8U);
  EXPECT_EQ(seen[6].planned_ns, st.first_planned_ns + 8 * kPeriod);
  EXPECT_EQ(seen[6].wake_ns, seen[6].planned_ns);  // back on the grid, not re-based on the late end
  EXPECT_EQ(seen.back().planned_ns, st.first_planned_ns + 19 * kPeriod);
}

TEST(PeriodicAccounting, EndingExactlyOnTheNextStartIsNoMiss) {
  ScriptedClock clock;
  rt::LoopStats st;
  rt::run_periodic_with_clock(clock, config(5), st, [&](rt::StepContext&) { clock.t_ns += kPeriod; });
  EXPECT_EQ(st.late_ends, 0U);
  EXPECT_EQ(st.skipped_periods, 0U);
  EXPECT_EQ(st.cycles, 5U);
}

TEST(PeriodicAccounting, SlowOverrunOverBudgetAndDelayingTheFastLoop) {
  ScriptedClock clock;
  rt::PeriodicConfig cfg = config(40);
  cfg.slow_budget_ns = 15'000;
  rt::LoopStats st;
  rt::run_periodic_with_clock(clock, cfg, st, [&](rt::StepContext& c) {
    c.slow = c.cycle % 10U == 9U;
    if (!c.slow) {
      clock.t_ns += 1'000;
    } else if (c.cycle == 9) {
      clock.t_ns += 10'000;  // within budget
    } else if (c.cycle == 19) {
      clock.t_ns += 20'000;  // over budget, next fast start on time
    } else {
      clock.t_ns += 60'000;  // over budget and past the next fast start
    }
  });
  EXPECT_EQ(st.slow_cycles, 4U);
  EXPECT_EQ(st.slow_over_budget, 3U);
  EXPECT_EQ(st.slow_delayed_fast, 2U);
  EXPECT_EQ(st.slow_overruns, 3U);
  EXPECT_EQ(st.skipped_periods, 1U);  // cycle 30's start passed during cycle 29 (the last grid point 39 has no successor)
  EXPECT_EQ(st.exec_slow.max_ns(), 60'000);
}

TEST(PeriodicAccounting, StopEndsTheRunAfterThatStep) {
  ScriptedClock clock;
  rt::LoopStats st;
  rt::run_periodic_with_clock(clock, config(100), st, [&](rt::StepContext& c) { c.stop = c.cycle == 3; });
  EXPECT_EQ(st.cycles, 4U);
  EXPECT_EQ(st.periods, 4U);
}

TEST(PeriodicAccounting, HybridSpinsToThePlannedStart) {
  ScriptedClock clock;
  clock.now_step_ns = 100;
  // the kernel wakes 5 us late: within a 10 us margin except on sleep 4
  clock.wake_latency_ns = [](std::uint64_t i) { return i == 4 ? std::int64_t{12'000} : std::int64_t{5'000}; };
  rt::PeriodicConfig cfg = config(10);
  cfg.spin_margin_ns = 10'000;
  cfg.start_delay_ns = 1'000'000;  // the first sleep starts before its margin too
  rt::LoopStats st;
  std::vector<Seen> seen;
  rt::run_periodic_with_clock(clock, cfg, st, [&](rt::StepContext& c) { seen.push_back({c.cycle, c.planned_ns, c.wake_ns}); });
  EXPECT_EQ(st.spin_missed, 1U);
  ASSERT_EQ(seen.size(), 10U);
  for (const Seen& s : seen) {
    EXPECT_GE(s.wake_ns, s.planned_ns);
    if (s.cycle != 4) {
      EXPECT_LT(s.wake_ns - s.planned_ns, 200);  // the spin ends on the first clock read past the start
    }
  }
  EXPECT_EQ(seen[4].wake_ns - seen[4].planned_ns, 2'000 + 100);
  EXPECT_GT(st.spin_total_ns, 0);
}

TEST(PeriodicAccounting, MissesArePushedAsEvents) {
  ScriptedClock clock;
  rt::EventRing ring;
  rt::PeriodicConfig cfg = config(20);
  cfg.events = &ring;
  rt::LoopStats st;
  rt::run_periodic_with_clock(clock, cfg, st, [&](rt::StepContext& c) {
    c.slow = c.cycle == 9;
    clock.t_ns += c.cycle == 9 ? 2 * kPeriod + 10 : 500;
  });
  rt::LoopEvent ev{};
  ASSERT_TRUE(ring.try_pop(ev));
  EXPECT_EQ(ev.cycle, 9U);
  EXPECT_EQ(ev.skipped_after, 2U);
  EXPECT_EQ(ev.flags, rt::kEventLateEnd | rt::kEventSkipped | rt::kEventSlowOverrun);
  EXPECT_FALSE(ring.try_pop(ev));
  EXPECT_DOUBLE_EQ(st.misses_per_million(), (1.0 + 2.0) * 1e6 / 20.0);
}
