#pragma once
// Discrete preview LQ servo (Tomizuka / Katayama incremental form) for the
// feedback-linearised fuel-pump drive; paper section 2.2, Eq.(29)-(36), sampled.
//
// Linear model after feedback linearisation (paper Eq.(17)-(18)):
//   z = [id, omega, domega/dt], v = [v1, v2], y = [id, omega]
//   A = [[0,0,0],[0,0,1],[0,0,0]], B = [[1,0],[0,0],[0,1]], C = [[1,0,0],[0,1,0]]
// ZOH at the slow period Ts: z(k+1) = Phi z(k) + Gamma v(k).
// Augmented incremental system, x~(k) = [e(k); dz(k)], e = y - yd, dz(k) = z(k) - z(k-1):
//   x~(k+1) = A~ x~(k) + B~ dv(k) + G~ dyd(k+1)
//   A~ = [[I2, C Phi], [0, Phi]], B~ = [[C Gamma], [Gamma]], G~ = [[-I2], [0]]
// Cost sum x~' Q~ x~ + dv' R dv, Q~ = diag(Qe, Qz). DARE solved by SDA.
//   K = (R + B~'PB~)^-1, F0 = -K B~'PA~ = [Fe | Fz], xi = A~ + B~ F0,
//   Fp[j-1] = -K B~' (xi')^(j-1) P G~, j = 1..M, M = round(l_y / Ts)
// Law (see fuelpump/core/preview_gains.hpp):
//   dv(k) = Fe e(k) + Fz dz(k) + sum_{j=1..M} Fp[j-1] dyd(k+j),  v(k) = v(k-1) + dv(k)
#include "fuelpump/core/preview_gains.hpp"
#include "fuelpump/design/linalg.hpp"

#include <Eigen/Dense>

#include <array>
#include <complex>
#include <cstddef>
#include <vector>

namespace fuelpump::design {

// Acceptance limit of DesignResult::riccati_residual: above it the tool warns and
// refuses to write a firmware header (extreme weight ratios make the DARE ill-conditioned).
inline constexpr double kRiccatiResidualLimit = 1e-9;

// Units of the weights (per slow-loop step):
//   Qe on e  = [id error in A, omega error in rad/s]        -> 1/A^2, 1/(rad/s)^2
//   Qz on dz = [d id in A, d omega in rad/s, d domega in rad/s^2] per step
//   R  on dv = [d v1 in A/s, d v2 in rad/s^3] per step
struct DesignSpec {
  double slow_period_s = 0.5e-3;  // Ts, 2 kHz slow loop
  double preview_s = 2e-3;        // l_y, paper: 2 ms
  std::array<double, 2> Qe{1e4, 1e4};
  std::array<double, 3> Qz{1.0, 1.0, 1e-6};
  std::array<double, 2> R{1e-2, 1e-9};   // current loop ~225 Hz, speed loop ~294 Hz (zeta 0.5)
};

struct DesignResult {
  // Model
  Eigen::Matrix3d Phi;
  Eigen::Matrix<double, 3, 2> Gamma;
  Eigen::Matrix<double, 5, 5> A_tilde;
  Eigen::Matrix<double, 5, 2> B_tilde;
  Eigen::Matrix<double, 5, 2> G_tilde;
  // Solution
  Eigen::Matrix<double, 5, 5> P;
  Eigen::Matrix<double, 2, 5> F0;          // [Fe (2x2) | Fz (2x3)]
  std::vector<Eigen::Matrix2d> Fp;         // Fp[j-1] on dyd(k+j), size M
  Eigen::Matrix<double, 5, 5> closed_loop; // xi = A~ + B~ F0
  std::vector<std::complex<double>> closed_loop_eigenvalues;  // of xi, sorted: |z| desc, Im desc
  // The model, Q~ and R are block diagonal over the two loops, so xi splits into the
  // current loop (states e1, dz1) and the speed loop (states e2, dz2, dz3):
  std::vector<std::complex<double>> current_loop_eigenvalues;  // 2, same sort
  std::vector<std::complex<double>> speed_loop_eigenvalues;    // 3, same sort
  std::size_t preview_steps = 0;           // M
  double riccati_residual = 0.0;           // ||lhs - rhs||_F / ||P||_F
  int iterations = 0;                      // SDA doubling steps

  [[nodiscard]] Eigen::Matrix2d Fe() const { return F0.leftCols<2>(); }
  [[nodiscard]] Eigen::Matrix<double, 2, 3> Fz() const { return F0.rightCols<3>(); }
};

// Throws DesignError (a std::runtime_error) with a clear message on bad input
// (Ts <= 0, preview < 0, M > kMaxPreviewSteps, R not positive definite, Q not PSD,
// non-finite numbers), on a non-stabilisable / non-detectable problem and on
// SDA non-convergence.
DesignResult design_preview_servo(const DesignSpec& spec);

// Preview steps M = round(l_y / Ts) after validating spec (throws DesignError).
std::size_t preview_steps_of(const DesignSpec& spec);

template <class T>
fuelpump::core::PreviewGains<T> to_firmware_gains(const DesignResult& result,
                                                  const DesignSpec& spec) {
  if (result.Fp.size() != result.preview_steps ||
      result.preview_steps > fuelpump::core::kMaxPreviewSteps) {
    throw DesignError(DesignError::Kind::InvalidInput,
                      "to_firmware_gains: result has inconsistent preview length");
  }
  fuelpump::core::PreviewGains<T> g{};
  g.slow_period_s = static_cast<T>(spec.slow_period_s);
  g.preview_steps = result.preview_steps;
  for (Eigen::Index r = 0; r < 2; ++r) {
    const auto ru = static_cast<std::size_t>(r);
    for (Eigen::Index c = 0; c < 2; ++c) {
      g.Fe[ru][static_cast<std::size_t>(c)] = static_cast<T>(result.F0(r, c));
    }
    for (Eigen::Index c = 0; c < 3; ++c) {
      g.Fz[ru][static_cast<std::size_t>(c)] = static_cast<T>(result.F0(r, 2 + c));
    }
    for (std::size_t j = 0; j < result.preview_steps; ++j) {
      for (Eigen::Index c = 0; c < 2; ++c) {
        g.Fp[j][ru][static_cast<std::size_t>(c)] = static_cast<T>(result.Fp[j](r, c));
      }
    }
  }
  return g;
}

}  // namespace fuelpump::design
