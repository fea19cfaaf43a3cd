#pragma once
// Test-side helpers: what the firmware's modulator does (the plant only clamps).
#include <algorithm>
#include <array>

#include "fuelpump/plant/transforms.hpp"

namespace fuelpump::plant::test {

inline constexpr double kDutyCentre = 0.5;

// Phase references -> duties, min-max zero-sequence injection per three-phase set.
inline std::array<double, 6> duties_min_max(const PhaseArray& v_ref_V, double vdc_V) {
  std::array<double, 6> d{};
  for (std::size_t set = 0; set < 2; ++set) {
    const std::size_t k0 = 3 * set;
    const double vmax = std::max({v_ref_V[k0], v_ref_V[k0 + 1], v_ref_V[k0 + 2]});
    const double vmin = std::min({v_ref_V[k0], v_ref_V[k0 + 1], v_ref_V[k0 + 2]});
    const double v0 = -0.5 * (vmax + vmin);
    for (std::size_t k = k0; k < k0 + 3; ++k) d[k] = kDutyCentre + (v_ref_V[k] + v0) / vdc_V;
  }
  return d;
}

// d-q (rotor frame at theta_e) and x-y voltage command -> duties.
inline std::array<double, 6> duties_for_dqxy(double ud_V, double uq_V, double ux_V, double uy_V,
                                             double theta_e_rad, double vdc_V) {
  return duties_min_max(phase_from_dqxy(ud_V, uq_V, ux_V, uy_V, theta_e_rad), vdc_V);
}

// Per-set alpha-beta command (each set driven on its own) -> duties.
inline std::array<double, 6> duties_for_sets(const AlphaBeta& set1_V, const AlphaBeta& set2_V, double vdc_V) {
  PhaseArray v{};
  for (std::size_t k = 0; k < kPhases; ++k) {
    const AlphaBeta& u = (k < 3) ? set1_V : set2_V;
    v[k] = u.alpha * kCosAxis[k] + u.beta * kSinAxis[k];
  }
  return duties_min_max(v, vdc_V);
}

// Alpha-beta vector of one three-phase set alone: 2/3 sum_k v_k e^{j th_k}.
inline AlphaBeta set_alpha_beta(const PhaseArray& v, std::size_t set) {
  AlphaBeta r;
  for (std::size_t k = 3 * set; k < 3 * set + 3; ++k) {
    r.alpha += 2.0 / 3.0 * v[k] * kCosAxis[k];
    r.beta += 2.0 / 3.0 * v[k] * kSinAxis[k];
  }
  return r;
}

}  // namespace fuelpump::plant::test
