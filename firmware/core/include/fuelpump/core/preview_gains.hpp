#pragma once
// Gains of the discrete preview LQ servo (paper Eq.(30)-(36), discretised).
// Produced on the host by tools/design (fuelpump-design); consumed by the
// slow loop of the control core. Plain data, no heap, any scalar type.
//
// Linear model after feedback linearisation (Eq.(17)-(18)), sampled with a
// zero-order hold at the slow-loop period Ts:
//   z = [id_A, omega_rad_s, domega_rad_s2], v = [v1_A_s, v2_rad_s3]
//   y = [id_A, omega_rad_s]
// Incremental law (velocity form, so the integral of Eq.(34) is implicit):
//   dv(k) = Fe * e(k) + Fz * dz(k) + sum_{j=1..M} Fp[j-1] * dyd(k+j)
//   v(k)  = v(k-1) + dv(k)
// with e(k) = y(k) - yd(k), dz(k) = z(k) - z(k-1), dyd(k) = yd(k) - yd(k-1).
#include <cstddef>

namespace fuelpump::core {

inline constexpr std::size_t kMaxPreviewSteps = 32;

template <typename T>
struct PreviewGains {
  T slow_period_s{};
  std::size_t preview_steps{};            // M = round(l_y / Ts), <= kMaxPreviewSteps
  T Fe[2][2]{};                           // on e = y - yd
  T Fz[2][3]{};                           // on dz
  T Fp[kMaxPreviewSteps][2][2]{};         // Fp[j-1] on dyd(k+j)
};

}  // namespace fuelpump::core
