// The periodic driver on the real clock. Nothing here asserts a latency: only
// what must hold on any machine, however loaded.
#include <gtest/gtest.h>

#include <time.h>

#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <new>
#include <vector>

#include "fuelpump/rt/clock.hpp"
#include "fuelpump/rt/periodic.hpp"

namespace rt = fuelpump::rt;

// Allocation counter for the no-allocation test: counts only while armed.
namespace {
std::atomic<bool> g_count_allocations{false};
std::atomic<std::uint64_t> g_allocations{0};
}  // namespace

void* operator new(std::size_t n) {
  if (g_count_allocations.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace {

void spin_until(std::int64_t t_ns) {
  while (rt::monotonic_ns() < t_ns) rt::cpu_relax();
}

struct Seen {
  std::uint64_t cycle;
  std::int64_t planned_ns;
};

}  // namespace

TEST(PeriodicRealtime, CyclesAndSkipsAddUpToThePeriods) {
  rt::PeriodicConfig cfg;
  cfg.period_ns = 500'000;  // 2 kHz, 0.25 s
  cfg.periods = 500;
  rt::LoopStats st;
  rt::run_periodic(cfg, st, [](rt::StepContext& c) { c.slow = c.cycle % 10U == 9U; });
  EXPECT_EQ(st.periods, cfg.periods);
  EXPECT_EQ(st.cycles + st.skipped_periods, st.periods);
  EXPECT_EQ(st.latency.total(), st.cycles);
  EXPECT_EQ(st.exec.total(), st.cycles);
  EXPECT_EQ(st.exec_fast.total() + st.exec_slow.total(), st.cycles);
  EXPECT_EQ(st.period.total(), st.cycles - 1U);
  EXPECT_GE(st.latency.min_ns(), 0);  // absolute sleeps never wake early
  EXPECT_GE(st.end_ns, st.first_planned_ns + static_cast<std::int64_t>(cfg.periods - 1U) * cfg.period_ns);
}

TEST(PeriodicRealtime, SpinningPastThePeriodIsAMissAndTheGridHolds) {
  rt::PeriodicConfig cfg;
  cfg.period_ns = 2'000'000;
  cfg.periods = 20;
  std::vector<Seen> seen;
  seen.reserve(cfg.periods);
  rt::LoopStats st;
  // the 6th step spins to 2.5 periods past its planned start (whichever grid
  // point it runs on: a busy machine may have skipped some before)
  rt::run_periodic(cfg, st, [&](rt::StepContext& c) {
    seen.push_back({c.cycle, c.planned_ns});
    if (c.executed == 5) spin_until(c.planned_ns + 5 * c.period_ns / 2);
  });
  EXPECT_GE(st.late_ends, 1U);
  EXPECT_GE(st.deadline_misses, 1U);
  EXPECT_GE(st.skipped_periods, 2U);
  EXPECT_EQ(st.cycles + st.skipped_periods, cfg.periods);
  for (const Seen& s : seen) {
    EXPECT_EQ(s.planned_ns, st.first_planned_ns + static_cast<std::int64_t>(s.cycle) * cfg.period_ns);
  }
  ASSERT_GE(seen.size(), 7U);
  EXPECT_GE(seen[6].cycle, seen[5].cycle + 3U);  // two grid points passed while it ran
}

TEST(PeriodicRealtime, SleepingPastThePeriodIsAMiss) {
  rt::PeriodicConfig cfg;
  cfg.period_ns = 1'000'000;
  cfg.periods = 10;
  rt::LoopStats st;
  rt::run_periodic(cfg, st, [](rt::StepContext& c) {
    if (c.executed == 2) {
      const timespec ts{0, 1'500'000};  // 1.5 periods
      nanosleep(&ts, nullptr);
    }
  });
  EXPECT_GE(st.late_ends, 1U);
  EXPECT_GE(st.skipped_periods, 1U);
  EXPECT_EQ(st.cycles + st.skipped_periods, cfg.periods);
}

TEST(PeriodicRealtime, SlowStepOverItsBudgetIsCounted) {
  rt::PeriodicConfig cfg;
  cfg.period_ns = 1'000'000;
  cfg.periods = 40;
  cfg.slow_budget_ns = 200'000;
  rt::LoopStats st;
  rt::run_periodic(cfg, st, [](rt::StepContext& c) {
    c.slow = c.executed % 10U == 9U;
    if (c.slow) spin_until(c.planned_ns + 300'000);  // past the 200 us budget
  });
  EXPECT_EQ(st.slow_cycles, st.exec_slow.total());
  EXPECT_GE(st.slow_cycles, 1U);
  EXPECT_EQ(st.slow_over_budget, st.slow_cycles);
  EXPECT_EQ(st.slow_overruns, st.slow_cycles);
}

TEST(PeriodicRealtime, HybridModeKeepsTheSameAccounting) {
  rt::PeriodicConfig cfg;
  cfg.period_ns = 500'000;
  cfg.periods = 200;
  cfg.spin_margin_ns = 100'000;
  rt::LoopStats st;
  rt::run_periodic(cfg, st, [](rt::StepContext&) {});
  EXPECT_EQ(st.cycles + st.skipped_periods, cfg.periods);
  EXPECT_GE(st.latency.min_ns(), 0);
  EXPECT_LE(st.spin_missed, st.cycles);
}

TEST(PeriodicRealtime, NoAllocationInTheLoop) {
  rt::PeriodicConfig cfg;
  cfg.period_ns = 200'000;
  cfg.periods = 100;
  rt::EventRing ring;
  cfg.events = &ring;
  auto st = std::make_unique<rt::LoopStats>();
  volatile float acc = 0.0F;
  g_allocations = 0;
  g_count_allocations = true;
  rt::run_periodic(cfg, *st, [&](rt::StepContext& c) {
    acc = acc + 1.0F;
    c.slow = c.cycle % 10U == 9U;
    if (c.executed == 50) spin_until(c.planned_ns + c.period_ns + 1);  // an event on the ring too
  });
  g_count_allocations = false;
  EXPECT_EQ(g_allocations.load(), 0U);
  EXPECT_EQ(st->cycles + st->skipped_periods, cfg.periods);
  EXPECT_GE(ring.pushed(), 1U);
}
