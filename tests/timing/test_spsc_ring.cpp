#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
#include <thread>

#include "fuelpump/rt/spsc_ring.hpp"

namespace rt = fuelpump::rt;

TEST(SpscRing, FillsToCapacityThenCountsOverflow) {
  rt::SpscRing<std::uint64_t, 8> ring;
  for (std::uint64_t i = 0; i < 8; ++i) EXPECT_TRUE(ring.try_push(i));
  for (std::uint64_t i = 0; i < 5; ++i) EXPECT_FALSE(ring.try_push(100 + i));
  EXPECT_EQ(ring.dropped(), 5U);
  EXPECT_EQ(ring.size(), 8U);
  std::uint64_t v = 0;
  for (std::uint64_t i = 0; i < 8; ++i) {
    ASSERT_TRUE(ring.try_pop(v));
    EXPECT_EQ(v, i);
  }
  EXPECT_FALSE(ring.try_pop(v));
  EXPECT_TRUE(ring.try_push(42));  // room again
  ASSERT_TRUE(ring.try_pop(v));
  EXPECT_EQ(v, 42U);
}

// Producer and consumer on two threads; the producer never outruns the ring
// (it waits for room between bursts), so nothing may be lost or reordered.
TEST(SpscRing, ConcurrentLosesNothingWhenNotFull) {
  constexpr std::uint64_t kCount = 1'000'000;
  constexpr std::size_t kCap = 1024;
  static rt::SpscRing<std::uint64_t, kCap> ring;
  std::thread producer([] {
    for (std::uint64_t i = 0; i < kCount; ++i) {
      while (ring.size() >= kCap) std::this_thread::yield();  // only ever waits for room
      EXPECT_TRUE(ring.try_push(i));
    }
  });
  std::uint64_t expected = 0;
  std::uint64_t v = 0;
  while (expected < kCount) {
    if (ring.try_pop(v)) {
      ASSERT_EQ(v, expected);
      ++expected;
    }
  }
  producer.join();
  EXPECT_EQ(ring.dropped(), 0U);
  EXPECT_EQ(ring.pushed(), kCount);
  EXPECT_EQ(ring.popped(), kCount);
}

// The producer pushes as fast as it can, never waiting: whatever does not fit
// is counted, and what arrives arrives in order, exactly once.
TEST(SpscRing, ConcurrentOverflowIsCountedNeverBlocking) {
  constexpr std::uint64_t kCount = 2'000'000;
  static rt::SpscRing<std::uint64_t, 64> ring;
  std::atomic<bool> done{false};
  std::uint64_t accepted = 0;
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kCount; ++i) accepted += ring.try_push(i) ? 1U : 0U;
    done.store(true, std::memory_order_release);
  });
  std::uint64_t received = 0;
  std::uint64_t last = 0;
  bool first = true;
  std::uint64_t v = 0;
  for (;;) {
    const bool finished = done.load(std::memory_order_acquire);
    while (ring.try_pop(v)) {
      if (!first) {
        ASSERT_GT(v, last);
      }
      first = false;
      last = v;
      ++received;
    }
    if (finished) break;
  }
  producer.join();
  EXPECT_EQ(received, accepted);
  EXPECT_EQ(received + ring.dropped(), kCount);
}
