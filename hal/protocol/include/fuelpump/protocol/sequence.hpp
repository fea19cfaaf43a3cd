#pragma once
// Frame counters of the HIL link (PwmCommand, SensorFrame: u32, +1 per frame).
//
// Lockstep: the plant sends SensorFrame n; the firmware answers with PwmCommand
// whose sensor_counter is n; the plant applies the duties for one PWM period and
// sends SensorFrame n + 1. Each side feeds the counters it receives to a
// SequenceTracker; anything but kNext is a lost, repeated or reordered frame, which
// the UDP and vcan transports never produce in lockstep (tests/hal check 10^4).
#include <cstdint>

namespace fuelpump::protocol {

enum class SeqEvent : std::uint8_t {
  kFirst = 0,      // first counter seen (or after reset())
  kNext = 1,       // last + 1
  kRepeated = 2,   // == last
  kGap = 3,        // last + 2 .. last + 2^31: missed() grows by the frames skipped
  kBackwards = 4,  // anything else (older than last)
};

class SequenceTracker {
 public:
  constexpr SeqEvent observe(std::uint32_t counter) {
    if (!started_) {
      started_ = true;
      last_ = counter;
      return SeqEvent::kFirst;
    }
    const std::uint32_t delta = counter - last_;  // modulo 2^32
    if (delta == 0U) {
      ++repeated_;
      return SeqEvent::kRepeated;
    }
    if (delta >= 0x80000000U) {
      ++backwards_;
      return SeqEvent::kBackwards;
    }
    last_ = counter;
    if (delta == 1U) {
      ++in_order_;
      return SeqEvent::kNext;
    }
    ++gaps_;
    missed_ += delta - 1U;
    return SeqEvent::kGap;
  }
  constexpr void reset() { *this = SequenceTracker{}; }

  constexpr bool started() const { return started_; }
  constexpr std::uint32_t last() const { return last_; }
  constexpr std::uint32_t expected() const { return last_ + 1U; }
  constexpr std::uint64_t in_order() const { return in_order_; }
  constexpr std::uint64_t gaps() const { return gaps_; }
  constexpr std::uint64_t missed() const { return missed_; }
  constexpr std::uint64_t repeated() const { return repeated_; }
  constexpr std::uint64_t backwards() const { return backwards_; }

 private:
  bool started_ = false;
  std::uint32_t last_ = 0;
  std::uint64_t in_order_ = 0;
  std::uint64_t gaps_ = 0;
  std::uint64_t missed_ = 0;
  std::uint64_t repeated_ = 0;
  std::uint64_t backwards_ = 0;
};

}  // namespace fuelpump::protocol
