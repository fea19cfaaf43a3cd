#pragma once
// Single-producer single-consumer ring of received CAN frames: the FDCAN interrupt
// pushes, the main loop pops. 32-bit indices (atomic loads and stores on the
// Cortex-M4), no heap, a push into a full ring is dropped and counted. Host-tested.
#include <atomic>
#include <cstdint>

#include "fuelpump/hal/can_frame.hpp"

namespace fuelpump::targets::stm32g4 {

template <std::uint32_t Capacity>
class FrameRing {
  static_assert(Capacity >= 2u && (Capacity & (Capacity - 1u)) == 0u, "Capacity must be a power of two");
  static_assert(std::atomic<std::uint32_t>::is_always_lock_free, "needs lock-free 32-bit atomics");

 public:
  using Frame = fuelpump::hal::CanFrame;

  bool push(const Frame& f) {  // producer only
    const std::uint32_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_.load(std::memory_order_acquire) == Capacity) {
      dropped_.store(dropped_.load(std::memory_order_relaxed) + 1u, std::memory_order_relaxed);
      return false;
    }
    slots_[head & (Capacity - 1u)] = f;
    head_.store(head + 1u, std::memory_order_release);
    return true;
  }

  bool pop(Frame& out) {  // consumer only
    const std::uint32_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_.load(std::memory_order_acquire)) return false;
    out = slots_[tail & (Capacity - 1u)];
    tail_.store(tail + 1u, std::memory_order_release);
    return true;
  }

  std::uint32_t size() const {
    return head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_acquire);
  }
  std::uint32_t dropped() const { return dropped_.load(std::memory_order_relaxed); }

 private:
  std::atomic<std::uint32_t> head_{0u};
  std::atomic<std::uint32_t> tail_{0u};
  std::atomic<std::uint32_t> dropped_{0u};
  Frame slots_[Capacity] = {};
};

}  // namespace fuelpump::targets::stm32g4
