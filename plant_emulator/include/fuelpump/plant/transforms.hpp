#pragma once
#include "fuelpump/plant/det_math.hpp"
// Vector space decomposition (VSD) of the asymmetrical six-phase machine and the
// Park rotation, amplitude invariant.
//
// Phase order everywhere: a1 b1 c1 a2 b2 c2 (index 0..5).
// Electrical phase axes: a1 0, b1 120, c1 240, a2 30, b2 150, c2 270 deg
// (two three-phase sets 30 deg apart, isolated neutrals).
//
// Forward (phase -> alpha, beta, x, y, zero1, zero2), factor 1/3:
//   alpha = 1/3 sum_k v_k cos(th_k)      beta = 1/3 sum_k v_k sin(th_k)
//   x     = 1/3 sum_k v_k cos(5 th_k)    y    = 1/3 sum_k v_k sin(5 th_k)
//   zero1 = 1/3 (v_a1 + v_b1 + v_c1)     zero2 = 1/3 (v_a2 + v_b2 + v_c2)
// The six rows are orthogonal with squared norm 3 (before the 1/3), so the inverse
// is the transpose without the factor:
//   v_k = alpha cos(th_k) + beta sin(th_k) + x cos(5 th_k) + y sin(5 th_k) + zero_set(k)
// Power: sum_k v_k i_k = 3 (v_alpha i_alpha + v_beta i_beta + v_x i_x + v_y i_y
//                           + v_zero1 i_zero1 + v_zero2 i_zero2);
// the zero-sequence currents vanish with isolated neutrals.
// A balanced six-phase set v_k = V cos(w t - th_k) maps to alpha + j beta = V e^{j w t}, x = y = 0.
//
// Park, rotor d axis at electrical angle th_e = p theta_m from the a1 axis:
//   d =  alpha cos(th_e) + beta sin(th_e)      alpha = d cos(th_e) - q sin(th_e)
//   q = -alpha sin(th_e) + beta cos(th_e)      beta  = d sin(th_e) + q cos(th_e)
// The x-y subspace stays in the stationary frame (Eq.(3) has no rotation terms).
#include <array>
#include <cmath>
#include <cstddef>

namespace fuelpump::plant {

inline constexpr std::size_t kPhases = 6;
using PhaseArray = std::array<double, kPhases>;

inline constexpr double kHalf = 0.5;
inline constexpr double kHalfSqrt3 = 0.86602540378443864676;  // cos 30 deg

// Electrical phase axes in rad and their exact cos/sin (and of 5x the angle).
inline constexpr PhaseArray kPhaseAxis_rad = {0.0, 2.0 * 3.14159265358979323846 / 3.0,
                                              4.0 * 3.14159265358979323846 / 3.0,
                                              3.14159265358979323846 / 6.0,
                                              5.0 * 3.14159265358979323846 / 6.0,
                                              3.0 * 3.14159265358979323846 / 2.0};
inline constexpr PhaseArray kCosAxis = {1.0, -kHalf, -kHalf, kHalfSqrt3, -kHalfSqrt3, 0.0};
inline constexpr PhaseArray kSinAxis = {0.0, kHalfSqrt3, -kHalfSqrt3, kHalf, kHalf, -1.0};
// 5 x (0, 120, 240, 30, 150, 270) = (0, 240, 120, 150, 30, 270) mod 360
inline constexpr PhaseArray kCos5Axis = {1.0, -kHalf, -kHalf, -kHalfSqrt3, kHalfSqrt3, 0.0};
inline constexpr PhaseArray kSin5Axis = {0.0, -kHalfSqrt3, kHalfSqrt3, kHalf, kHalf, -1.0};
inline constexpr double kVsdScale = 1.0 / 3.0;  // amplitude invariant

// Generic components: the same transform serves currents (A) and voltages (V).
struct VsdVector {
  double alpha = 0.0;
  double beta = 0.0;
  double x = 0.0;
  double y = 0.0;
  double zero1 = 0.0;  // set 1 (a1 b1 c1) mean
  double zero2 = 0.0;  // set 2 (a2 b2 c2) mean
};

struct AlphaBeta {
  double alpha = 0.0;
  double beta = 0.0;
};

struct Dq {
  double d = 0.0;
  double q = 0.0;
};

inline VsdVector vsd_forward(const PhaseArray& v) {
  VsdVector r;
  for (std::size_t k = 0; k < kPhases; ++k) {
    r.alpha += v[k] * kCosAxis[k];
    r.beta += v[k] * kSinAxis[k];
    r.x += v[k] * kCos5Axis[k];
    r.y += v[k] * kSin5Axis[k];
  }
  r.alpha *= kVsdScale;
  r.beta *= kVsdScale;
  r.x *= kVsdScale;
  r.y *= kVsdScale;
  r.zero1 = kVsdScale * (v[0] + v[1] + v[2]);
  r.zero2 = kVsdScale * (v[3] + v[4] + v[5]);
  return r;
}

inline PhaseArray vsd_inverse(const VsdVector& s) {
  PhaseArray v{};
  for (std::size_t k = 0; k < kPhases; ++k) {
    const double zero = (k < 3) ? s.zero1 : s.zero2;
    v[k] = s.alpha * kCosAxis[k] + s.beta * kSinAxis[k] + s.x * kCos5Axis[k] + s.y * kSin5Axis[k] + zero;
  }
  return v;
}

// Park with precomputed c = cos(th_e), s = sin(th_e) (the plant's inner loop).
inline Dq park(double alpha, double beta, double c, double s) {
  return Dq{alpha * c + beta * s, -alpha * s + beta * c};
}
inline AlphaBeta inverse_park(double d, double q, double c, double s) {
  return AlphaBeta{d * c - q * s, d * s + q * c};
}
inline Dq park(const AlphaBeta& ab, double theta_e_rad) {
  const SinCosD sc = det_sin_cos(theta_e_rad);
  return park(ab.alpha, ab.beta, sc.c, sc.s);
}
inline AlphaBeta inverse_park(const Dq& dq, double theta_e_rad) {
  const SinCosD sc = det_sin_cos(theta_e_rad);
  return inverse_park(dq.d, dq.q, sc.c, sc.s);
}

// Phase quantities from d-q (rotor frame) and x-y (stationary), zero sequence 0.
inline PhaseArray phase_from_dqxy(double d, double q, double x, double y, double theta_e_rad) {
  const AlphaBeta ab = inverse_park(Dq{d, q}, theta_e_rad);
  return vsd_inverse(VsdVector{ab.alpha, ab.beta, x, y, 0.0, 0.0});
}

}  // namespace fuelpump::plant
