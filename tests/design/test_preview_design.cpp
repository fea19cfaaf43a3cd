// The preview LQ servo design: Riccati solution, closed form of the preview gains,
// closed-loop behaviour on the linear model, input validation.
#include "fuelpump/design/preview_design.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>

namespace fd = fuelpump::design;
using Eigen::MatrixXd;

namespace {

const fd::DesignResult& default_design() {
  static const fd::DesignResult r = fd::design_preview_servo(fd::DesignSpec{});
  return r;
}

fd::DesignError::Kind kind_of(const fd::DesignSpec& spec) {
  try {
    (void)fd::design_preview_servo(spec);
  } catch (const fd::DesignError& e) {
    return e.kind();
  }
  ADD_FAILURE() << "design_preview_servo accepted the spec";
  return fd::DesignError::Kind::NoConvergence;
}

MatrixXd Q_tilde(const fd::DesignSpec& s) {
  Eigen::VectorXd d(5);
  d << s.Qe[0], s.Qe[1], s.Qz[0], s.Qz[1], s.Qz[2];
  return d.asDiagonal();
}

MatrixXd R_of(const fd::DesignSpec& s) { return Eigen::Vector2d(s.R[0], s.R[1]).asDiagonal(); }

// Linear model in closed loop with the exact firmware law; yd steps at k_step.
struct SimResult {
  double cost = 0.0;  // sum x~' Q~ x~ + dv' R dv
  Eigen::Vector2d final_error = Eigen::Vector2d::Zero();
  Eigen::Vector3d final_dz = Eigen::Vector3d::Zero();
};

SimResult simulate(const fd::DesignResult& r, const fd::DesignSpec& spec, bool use_preview) {
  const auto g = fd::to_firmware_gains<double>(r, spec);
  const Eigen::Vector2d step(-5.0, 100.0);  // id to -5 A, omega to 100 rad/s
  constexpr int k_step = 20;
  constexpr int n_steps = 400;
  const auto yd = [&](int k) -> Eigen::Vector2d {
    return k >= k_step ? step : Eigen::Vector2d::Zero();
  };
  const MatrixXd Q = Q_tilde(spec);
  const MatrixXd R = R_of(spec);
  Eigen::Vector3d z = Eigen::Vector3d::Zero();
  Eigen::Vector3d z_prev = Eigen::Vector3d::Zero();
  Eigen::Vector2d v = Eigen::Vector2d::Zero();
  SimResult out;
  for (int k = 0; k < n_steps; ++k) {
    const Eigen::Vector2d y(z(0), z(1));
    const Eigen::Vector2d e = y - yd(k);
    const Eigen::Vector3d dz = z - z_prev;
    Eigen::Vector2d dv = Eigen::Vector2d::Zero();
    for (std::size_t i = 0; i < 2; ++i) {
      const auto ii = static_cast<Eigen::Index>(i);
      for (std::size_t c = 0; c < 2; ++c) dv(ii) += g.Fe[i][c] * e(static_cast<Eigen::Index>(c));
      for (std::size_t c = 0; c < 3; ++c) dv(ii) += g.Fz[i][c] * dz(static_cast<Eigen::Index>(c));
      if (use_preview) {
        for (std::size_t j = 1; j <= g.preview_steps; ++j) {
          const int kj = k + static_cast<int>(j);
          const Eigen::Vector2d dyd = yd(kj) - yd(kj - 1);
          for (std::size_t c = 0; c < 2; ++c) {
            dv(ii) += g.Fp[j - 1][i][c] * dyd(static_cast<Eigen::Index>(c));
          }
        }
      }
    }
    Eigen::Matrix<double, 5, 1> x;
    x << e, dz;
    out.cost += x.dot(Q * x) + dv.dot(R * dv);
    v += dv;
    z_prev = z;
    z = r.Phi * z + r.Gamma * v;
    out.final_error = e;
    out.final_dz = dz;
  }
  return out;
}

}  // namespace

TEST(PreviewDesign, DefaultRiccatiResidualIsSmall) {
  EXPECT_LT(default_design().riccati_residual, 1e-9);
}

TEST(PreviewDesign, DefaultRiccatiResidualRecomputedIndependently) {
  const fd::DesignResult& r = default_design();
  const fd::DesignSpec spec;
  const MatrixXd A = r.A_tilde, B = r.B_tilde, P = r.P;
  const MatrixXd S = R_of(spec) + B.transpose() * P * B;
  const MatrixXd rhs = A.transpose() * P * A -
                       A.transpose() * P * B * S.inverse() * B.transpose() * P * A + Q_tilde(spec);
  EXPECT_LT((P - rhs).norm() / P.norm(), 1e-9);
}

TEST(PreviewDesign, DefaultClosedLoopIsStable) {
  const fd::DesignResult& r = default_design();
  ASSERT_EQ(r.closed_loop_eigenvalues.size(), 5u);
  for (const auto& z : r.closed_loop_eigenvalues) EXPECT_LT(std::abs(z), 1.0) << z;
}

TEST(PreviewDesign, LoopEigenvaluesPartitionTheClosedLoopSpectrum) {
  const fd::DesignResult& r = default_design();
  ASSERT_EQ(r.current_loop_eigenvalues.size(), 2u);
  ASSERT_EQ(r.speed_loop_eigenvalues.size(), 3u);
  std::vector<std::complex<double>> parts = r.current_loop_eigenvalues;
  parts.insert(parts.end(), r.speed_loop_eigenvalues.begin(), r.speed_loop_eigenvalues.end());
  for (const auto& z : r.closed_loop_eigenvalues) {
    double best = std::numeric_limits<double>::infinity();
    for (const auto& w : parts) best = std::min(best, std::abs(z - w));
    EXPECT_LT(best, 1e-9) << z;
  }
}

TEST(PreviewDesign, DefaultPreviewLengthIsFourSteps) {
  EXPECT_EQ(default_design().preview_steps, 4u);
  EXPECT_EQ(default_design().Fp.size(), 4u);
}

TEST(PreviewDesign, DefaultPreviewGainsDecayWithHorizon) {
  const fd::DesignResult& r = default_design();
  ASSERT_GE(r.Fp.size(), 2u);
  for (std::size_t j = 1; j < r.Fp.size(); ++j) {
    EXPECT_LT(r.Fp[j].norm(), r.Fp[j - 1].norm()) << "j = " << j + 1;
  }
}

TEST(PreviewDesign, ZeroPreviewIsAllowed) {
  fd::DesignSpec spec;
  spec.preview_s = 0.0;
  const fd::DesignResult r = fd::design_preview_servo(spec);
  EXPECT_EQ(r.preview_steps, 0u);
  EXPECT_TRUE(r.Fp.empty());
  EXPECT_LT((r.F0 - default_design().F0).norm(), 1e-12 * default_design().F0.norm());
}

// The closed form Fp[j-1] = -K B~'(xi')^(j-1) P G~ must be the optimal gain of the
// full LQ problem in which the M previewed increments are shift-register states.
class BigAugmentedDare : public ::testing::TestWithParam<int> {};

TEST_P(BigAugmentedDare, GainBlocksEqualClosedForm) {
  const int M = GetParam();
  fd::DesignSpec spec;
  spec.preview_s = M * spec.slow_period_s;
  const fd::DesignResult r = fd::design_preview_servo(spec);
  ASSERT_EQ(r.preview_steps, static_cast<std::size_t>(M));

  const Eigen::Index n = 5 + 2 * M;
  MatrixXd A = MatrixXd::Zero(n, n);
  A.topLeftCorner(5, 5) = r.A_tilde;
  A.block(0, 5, 5, 2) = r.G_tilde;  // dyd(k+1) drives x~(k+1)
  for (int j = 0; j + 1 < M; ++j) A.block(5 + 2 * j, 5 + 2 * (j + 1), 2, 2).setIdentity();
  MatrixXd B = MatrixXd::Zero(n, 2);
  B.topRows(5) = r.B_tilde;
  MatrixXd Q = MatrixXd::Zero(n, n);
  Q.topLeftCorner(5, 5) = Q_tilde(spec);
  const MatrixXd R = R_of(spec);

  const fd::DareSolution big = fd::solve_dare_sda(A, B, Q, R);
  const MatrixXd S = R + B.transpose() * big.P * B;
  const MatrixXd F = -S.llt().solve(B.transpose() * big.P * A);

  EXPECT_LT((F.leftCols(5) - r.F0).norm(), 1e-9 * r.F0.norm());
  for (int j = 0; j < M; ++j) {
    const MatrixXd Fj = F.block(0, 5 + 2 * j, 2, 2);
    EXPECT_LT((Fj - r.Fp[static_cast<std::size_t>(j)]).norm(),
              1e-9 * r.Fp[static_cast<std::size_t>(j)].norm())
        << "j = " << j + 1;
  }
}

INSTANTIATE_TEST_SUITE_P(PreviewSteps, BigAugmentedDare, ::testing::Values(1, 4, 8));

TEST(PreviewDesign, PreviewLowersTrackingCostOfAStep) {
  const fd::DesignSpec spec;
  const SimResult with = simulate(default_design(), spec, true);
  const SimResult without = simulate(default_design(), spec, false);
  EXPECT_LT(with.cost, without.cost);
}

TEST(PreviewDesign, StepIsTrackedWithZeroSteadyStateError) {
  const fd::DesignSpec spec;
  const SimResult s = simulate(default_design(), spec, true);
  EXPECT_LT(std::abs(s.final_error(0)), 1e-9 * 5.0);
  EXPECT_LT(std::abs(s.final_error(1)), 1e-9 * 100.0);
  EXPECT_LT(s.final_dz.norm(), 1e-9);
}

TEST(PreviewDesign, FirmwareGainsCarryTheBlocks) {
  const fd::DesignSpec spec;
  const fd::DesignResult& r = default_design();
  const auto g = fd::to_firmware_gains<double>(r, spec);
  EXPECT_EQ(g.slow_period_s, spec.slow_period_s);
  EXPECT_EQ(g.preview_steps, r.preview_steps);
  for (std::size_t i = 0; i < 2; ++i) {
    const auto ii = static_cast<Eigen::Index>(i);
    for (std::size_t c = 0; c < 2; ++c) EXPECT_EQ(g.Fe[i][c], r.F0(ii, static_cast<Eigen::Index>(c)));
    for (std::size_t c = 0; c < 3; ++c) {
      EXPECT_EQ(g.Fz[i][c], r.F0(ii, 2 + static_cast<Eigen::Index>(c)));
    }
    for (std::size_t j = 0; j < fuelpump::core::kMaxPreviewSteps; ++j) {
      for (std::size_t c = 0; c < 2; ++c) {
        const double want = j < r.preview_steps ? r.Fp[j](ii, static_cast<Eigen::Index>(c)) : 0.0;
        EXPECT_EQ(g.Fp[j][i][c], want);
      }
    }
  }
}

// ---- bad input: each spec below is wrong in exactly one way ----

TEST(PreviewDesignInput, RejectsZeroPeriod) {
  fd::DesignSpec s;
  s.slow_period_s = 0.0;
  EXPECT_EQ(kind_of(s), fd::DesignError::Kind::InvalidInput);
}

TEST(PreviewDesignInput, RejectsNegativePeriod) {
  fd::DesignSpec s;
  s.slow_period_s = -0.5e-3;
  EXPECT_EQ(kind_of(s), fd::DesignError::Kind::InvalidInput);
}

TEST(PreviewDesignInput, RejectsNegativePreview) {
  fd::DesignSpec s;
  s.preview_s = -1e-3;
  EXPECT_EQ(kind_of(s), fd::DesignError::Kind::InvalidInput);
}

TEST(PreviewDesignInput, RejectsPreviewLongerThanFirmwareBuffer) {
  fd::DesignSpec s;
  s.preview_s = 33 * s.slow_period_s;
  EXPECT_EQ(kind_of(s), fd::DesignError::Kind::InvalidInput);
}

TEST(PreviewDesignInput, AcceptsPreviewOfExactlyTheBuffer) {
  fd::DesignSpec s;
  s.preview_s = 32 * s.slow_period_s;
  EXPECT_EQ(fd::design_preview_servo(s).preview_steps, fuelpump::core::kMaxPreviewSteps);
}

TEST(PreviewDesignInput, RejectsZeroInputWeight) {
  fd::DesignSpec s;
  s.R[1] = 0.0;
  EXPECT_EQ(kind_of(s), fd::DesignError::Kind::InvalidInput);
}

TEST(PreviewDesignInput, RejectsNegativeStateWeight) {
  fd::DesignSpec s;
  s.Qz[0] = -1.0;
  EXPECT_EQ(kind_of(s), fd::DesignError::Kind::InvalidInput);
}

TEST(PreviewDesignInput, RejectsNonFiniteWeight) {
  fd::DesignSpec s;
  s.Qe[0] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(kind_of(s), fd::DesignError::Kind::InvalidInput);
}

TEST(PreviewDesignInput, RejectsUnweightedTrackingErrorAsNotDetectable) {
  fd::DesignSpec s;
  s.Qe[1] = 0.0;  // as printed in the paper: "Qe = diag(7e6, 0)"
  EXPECT_EQ(kind_of(s), fd::DesignError::Kind::NotDetectable);
}

TEST(PreviewDesignInput, ErrorMessageNamesTheOffendingWeight) {
  fd::DesignSpec s;
  s.R[0] = -1.0;
  try {
    (void)fd::design_preview_servo(s);
    FAIL() << "accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("R[0]"), std::string::npos) << e.what();
  }
}
