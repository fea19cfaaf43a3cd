// Not a host test: built by tests/firmware/test_fixed_m3_probe.cmake with
// arm-none-eabi-g++ for a Cortex-M3 with soft-float, then its symbols are
// checked: every integer op of the fixed-point layer instantiated here must
// compile to integer code only (no __aeabi_f* / __aeabi_d* / __aeabi_l* call;
// 64-bit unsigned division __aeabi_uldivmod is expected from div only).
#include <cstdint>

#include "fuelpump/core/fixed/fixed_math.hpp"

namespace fx = fuelpump::core::fixed;
using fx::Fixed;
using fx::SatCounter;

#define FIXED_PROBE extern "C" __attribute__((noinline, used))

FIXED_PROBE std::int32_t fixed_probe_add(std::int32_t a, std::int32_t b, SatCounter& c) {
  return fx::add(Fixed<24>::from_raw(a), Fixed<24>::from_raw(b), c).raw();
}
FIXED_PROBE std::int32_t fixed_probe_sub(std::int32_t a, std::int32_t b, SatCounter& c) {
  return fx::sub(Fixed<24>::from_raw(a), Fixed<24>::from_raw(b), c).raw();
}
FIXED_PROBE std::int32_t fixed_probe_neg_abs(std::int32_t a, SatCounter& c) {
  return fx::abs(fx::neg(Fixed<24>::from_raw(a), c), c).raw();
}
FIXED_PROBE std::int32_t fixed_probe_min_max_clamp(std::int32_t a, std::int32_t b, std::int32_t x) {
  const auto lo = fx::min(Fixed<24>::from_raw(a), Fixed<24>::from_raw(b));
  const auto hi = fx::max(Fixed<24>::from_raw(a), Fixed<24>::from_raw(b));
  return fx::clamp(Fixed<24>::from_raw(x), lo, hi).raw();
}
FIXED_PROBE int fixed_probe_compare(std::int32_t a, std::int32_t b) {
  return (Fixed<24>::from_raw(a) < Fixed<24>::from_raw(b)) + (Fixed<24>::from_raw(a) == Fixed<24>::from_raw(b));
}
FIXED_PROBE std::int32_t fixed_probe_mul(std::int32_t a, std::int32_t b, SatCounter& c) {
  return fx::mul(Fixed<24>::from_raw(a), Fixed<24>::from_raw(b), c).raw();
}
FIXED_PROBE std::int32_t fixed_probe_mul_mixed(std::int32_t a, std::int32_t b, SatCounter& c) {
  return fx::mul<20>(Fixed<59>::from_raw(a), Fixed<10>::from_raw(b), c).raw();  // shift 49
}
FIXED_PROBE std::int32_t fixed_probe_mul_up(std::int32_t a, std::int32_t b, SatCounter& c) {
  return fx::mul<40>(Fixed<10>::from_raw(a), Fixed<10>::from_raw(b), c).raw();
}
FIXED_PROBE std::int32_t fixed_probe_mulacc(const std::int32_t* a, const std::int32_t* b, SatCounter& c) {
  fx::MulAcc<44> acc;
  for (int i = 0; i < 3; ++i) acc.add(Fixed<24>::from_raw(a[i]), Fixed<20>::from_raw(b[i]), c);
  acc.add(Fixed<43>::from_raw(a[3]), Fixed<1>::from_raw(b[3]), c);
  return acc.result<20>(c).raw();
}
FIXED_PROBE std::int32_t fixed_probe_div(std::int32_t a, std::int32_t b, SatCounter& c) {
  return fx::div(Fixed<24>::from_raw(a), Fixed<24>::from_raw(b), c).raw();
}
FIXED_PROBE std::int32_t fixed_probe_div_small(std::int32_t a, std::int32_t b, SatCounter& c) {
  return fx::div<0>(Fixed<0>::from_raw(a), Fixed<0>::from_raw(b), c).raw();  // 32-bit UDIV path
}
FIXED_PROBE std::int32_t fixed_probe_div_wide(std::int32_t a, std::int32_t b, SatCounter& c) {
  return fx::div<40>(Fixed<0>::from_raw(a), Fixed<0>::from_raw(b), c).raw();  // two-stage path
}
FIXED_PROBE std::int32_t fixed_probe_rescale_down(std::int32_t a, SatCounter& c) {
  return fx::rescale<16>(Fixed<24>::from_raw(a), c).raw();
}
FIXED_PROBE std::int32_t fixed_probe_rescale_up(std::int32_t a, SatCounter& c) {
  return fx::rescale<24>(Fixed<16>::from_raw(a), c).raw();
}
FIXED_PROBE std::int32_t fixed_probe_sqrt(std::int32_t a, SatCounter& c) {
  return fx::sqrt_of(Fixed<24>::from_raw(a), c).raw();
}
FIXED_PROBE std::int32_t fixed_probe_sqrt_wide(std::int32_t a, SatCounter& c) {
  return fx::sqrt_of<40>(Fixed<30>::from_raw(a), c).raw();
}
FIXED_PROBE void fixed_probe_sin_cos(std::uint32_t turns, std::int32_t* s, std::int32_t* co) {
  const fx::SinCosQ30 sc = fx::sin_cos(fx::Angle{turns});
  *s = sc.s.raw();
  *co = sc.c.raw();
}
FIXED_PROBE std::uint32_t fixed_probe_angle(std::int32_t rad_q28, std::uint32_t b) {
  const fx::Angle a = fx::angle_add(fx::angle_from_radians(Fixed<28>::from_raw(rad_q28)), fx::Angle{b});
  return static_cast<std::uint32_t>(fx::signed_turns(a).raw()) + static_cast<std::uint32_t>(fx::radians_q28(a).raw());
}
