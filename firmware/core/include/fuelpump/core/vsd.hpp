#pragma once
// Six-phase vector space decomposition (two three-phase sets 30 deg apart,
// isolated neutrals), Park transform and the space-vector modulator.
// Phase order a1 b1 c1 a2 b2 c2 at electrical angles 0, 120, 240, 30, 150, 270 deg.
// Amplitude invariant (factor 1/3): a balanced set of amplitude I gives |i_ab| = I.
#include "fuelpump/core/scalar_math.hpp"

namespace fuelpump::core {

inline constexpr int kPhases = 6;

template <typename T>
struct PhaseAngles {
  // cos/sin of each phase axis, and of five times it (x-y subspace).
  static constexpr T h = T(0.5);
  static constexpr T r = T(0.866025403784438646764);  // sqrt(3)/2
  static constexpr T cos1[kPhases] = {T(1), -h, -h, r, -r, T(0)};
  static constexpr T sin1[kPhases] = {T(0), r, -r, h, h, T(-1)};
  static constexpr T cos5[kPhases] = {T(1), -h, -h, -r, r, T(0)};
  static constexpr T sin5[kPhases] = {T(0), -r, r, h, h, T(-1)};
};

template <typename T>
struct Vsd {
  T alpha, beta, x, y;
};

template <typename T>
struct Dq {
  T d, q;
};

template <typename T>
constexpr Vsd<T> vsd_from_phases(const T (&ph)[kPhases]) {
  using A = PhaseAngles<T>;
  Vsd<T> o{T(0), T(0), T(0), T(0)};
  for (int k = 0; k < kPhases; ++k) {
    o.alpha += A::cos1[k] * ph[k];
    o.beta += A::sin1[k] * ph[k];
    o.x += A::cos5[k] * ph[k];
    o.y += A::sin5[k] * ph[k];
  }
  constexpr T third = T(1.0 / 3.0);
  o.alpha *= third;
  o.beta *= third;
  o.x *= third;
  o.y *= third;
  return o;
}

// Inverse (zero-sequence components are zero with isolated neutrals).
template <typename T>
constexpr void phases_from_vsd(const Vsd<T>& v, T (&ph)[kPhases]) {
  using A = PhaseAngles<T>;
  for (int k = 0; k < kPhases; ++k) {
    ph[k] = A::cos1[k] * v.alpha + A::sin1[k] * v.beta + A::cos5[k] * v.x + A::sin5[k] * v.y;
  }
}

template <typename T>
constexpr Dq<T> park(T alpha, T beta, const SinCos<T>& th) {
  return {alpha * th.c + beta * th.s, -alpha * th.s + beta * th.c};
}

template <typename T>
constexpr void inverse_park(const Dq<T>& dq, const SinCos<T>& th, T& alpha, T& beta) {
  alpha = dq.d * th.c - dq.q * th.s;
  beta = dq.d * th.s + dq.q * th.c;
}

// Space-vector modulation of each three-phase set: min-max zero-sequence
// injection, so the linear range of each set is vdc/sqrt(3) in amplitude.
// Returns true when any duty had to be clamped (overmodulation).
template <typename T>
constexpr bool svpwm_duties(const T (&v_phase)[kPhases], T vdc_V, T (&duty)[kPhases]) {
  bool clamped = false;
  const T inv_vdc = T(1) / vdc_V;
  for (int set = 0; set < 2; ++set) {
    const int b = 3 * set;
    T vmax = v_phase[b];
    T vmin = v_phase[b];
    for (int k = 1; k < 3; ++k) {
      vmax = v_phase[b + k] > vmax ? v_phase[b + k] : vmax;
      vmin = v_phase[b + k] < vmin ? v_phase[b + k] : vmin;
    }
    const T offset = T(-0.5) * (vmax + vmin);
    for (int k = 0; k < 3; ++k) {
      const T d = T(0.5) + (v_phase[b + k] + offset) * inv_vdc;
      const T dc = clamp(d, T(0), T(1));
      clamped = clamped || (dc != d);
      duty[b + k] = dc;
    }
  }
  return clamped;
}

}  // namespace fuelpump::core
