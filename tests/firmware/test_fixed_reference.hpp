#pragma once
// Shared by the fixed-point property tests: input generators with a fixed
// seed and the exact references (x86-64 long double has a 64-bit mantissa, so
// a 32x32 product and a power-of-two scaling of it are exact in it; the
// quotient reference is exact 128-bit integer arithmetic).
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

namespace fuelpump::core::fixed::test {

static_assert(std::numeric_limits<long double>::digits >= 64, "the references need an x87 long double");

__extension__ typedef __int128 Int128;

inline constexpr int kRandomCases = 200000;

// INT32_MIN, INT32_MAX, 0, +-1 LSB and their neighbours.
inline std::vector<std::int32_t> edge_values() {
  return {INT32_MIN, INT32_MIN + 1, INT32_MIN + 2, -65536, -2, -1, 0, 1, 2, 65536, INT32_MAX - 2, INT32_MAX - 1,
          INT32_MAX};
}

// Half uniform over all of int32, half with a uniformly random bit length, so
// small magnitudes (where rounding and zero matter) are as frequent as large.
class RawGenerator {
 public:
  explicit RawGenerator(std::uint64_t seed) : rng_(seed) {}
  std::int32_t operator()() {
    const std::uint64_t u = rng_();
    if ((u & 1U) != 0U) return static_cast<std::int32_t>(static_cast<std::uint32_t>(u >> 32));
    const int bits = static_cast<int>((u >> 1) % 32U);  // 0..31 magnitude bits
    const std::uint64_t mag = (u >> 8) & ((std::uint64_t{1} << bits) - 1U);
    const bool negative = ((u >> 7) & 1U) != 0U;
    return negative ? static_cast<std::int32_t>(-static_cast<std::int64_t>(mag)) : static_cast<std::int32_t>(mag);
  }
  std::uint64_t bits64() { return rng_(); }

 private:
  std::mt19937_64 rng_;
};

struct Expected {
  std::int32_t raw;
  bool saturated;
};

// round-half-away of an exact long double value given in LSB, then saturate.
inline Expected round_saturate(long double lsb) {
  const long double r = std::round(lsb);
  if (r > static_cast<long double>(INT32_MAX)) return {INT32_MAX, true};
  if (r < static_cast<long double>(INT32_MIN)) return {INT32_MIN, true};
  return {static_cast<std::int32_t>(r), false};
}

// round-half-up (floor(x + 1/2)) of an exact long double value given in LSB, then
// saturate: the rounding of products, sums and shifts (fixed.hpp). x + 1/2 is exact for
// the values the tests pass (an int32 product, |.| < 2^62, scaled by a power of two:
// at most 63 significant bits with the half).
inline Expected round_up_saturate(long double lsb) {
  const long double r = std::floor(lsb + 0.5L);
  if (r > static_cast<long double>(INT32_MAX)) return {INT32_MAX, true};
  if (r < static_cast<long double>(INT32_MIN)) return {INT32_MIN, true};
  return {static_cast<std::int32_t>(r), false};
}

inline Expected clamp_exact(Int128 v) {
  if (v > INT32_MAX) return {INT32_MAX, true};
  if (v < INT32_MIN) return {INT32_MIN, true};
  return {static_cast<std::int32_t>(v), false};
}

}  // namespace fuelpump::core::fixed::test
