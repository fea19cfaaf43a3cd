#pragma once
// Lock-free single-producer single-consumer ring for log records leaving the
// real-time thread. The producer never blocks: a push into a full ring is
// dropped and counted. Free-running 64-bit indices (no wrap in practice),
// acquire/release on the index the other side writes, each index on its own
// cache line, and each side caches the other's index to avoid touching its
// line on every call.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <type_traits>

namespace fuelpump::rt {

template <typename T, std::size_t Capacity>
class SpscRing {
  static_assert(Capacity >= 2 && (Capacity & (Capacity - 1U)) == 0, "Capacity must be a power of two");
  static_assert(std::is_trivially_copyable_v<T>, "records are copied byte-wise");
  static_assert(std::atomic<std::uint64_t>::is_always_lock_free, "needs lock-free 64-bit atomics");
  static constexpr std::size_t kLine = 64;  // cache line on x86-64 and Cortex-A

 public:
  static constexpr std::size_t kCapacity = Capacity;

  // Producer side only.
  bool try_push(const T& v) noexcept {
    const std::uint64_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_cache_ == Capacity) {
      tail_cache_ = tail_.load(std::memory_order_acquire);
      if (head - tail_cache_ == Capacity) {
        dropped_.store(dropped_.load(std::memory_order_relaxed) + 1U, std::memory_order_relaxed);
        return false;
      }
    }
    slots_[head & kMask] = v;
    head_.store(head + 1U, std::memory_order_release);
    return true;
  }

  // Consumer side only.
  bool try_pop(T& out) noexcept {
    const std::uint64_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_cache_) {
      head_cache_ = head_.load(std::memory_order_acquire);
      if (tail == head_cache_) return false;
    }
    out = slots_[tail & kMask];
    tail_.store(tail + 1U, std::memory_order_release);
    return true;
  }

  // Either side; exact when the other side is idle.
  std::uint64_t pushed() const noexcept { return head_.load(std::memory_order_acquire); }
  std::uint64_t popped() const noexcept { return tail_.load(std::memory_order_acquire); }
  std::uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }
  std::size_t size() const noexcept { return static_cast<std::size_t>(pushed() - popped()); }

 private:
  static constexpr std::uint64_t kMask = Capacity - 1U;
  alignas(kLine) std::atomic<std::uint64_t> head_{0};   // written by the producer
  std::uint64_t tail_cache_ = 0;                        // producer's copy of tail_
  std::atomic<std::uint64_t> dropped_{0};               // written by the producer
  alignas(kLine) std::atomic<std::uint64_t> tail_{0};   // written by the consumer
  std::uint64_t head_cache_ = 0;                        // consumer's copy of head_
  alignas(kLine) T slots_[Capacity];
};

}  // namespace fuelpump::rt
