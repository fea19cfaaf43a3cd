#include "fuelpump/design/linalg.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <complex>
#include <sstream>

namespace fuelpump::design {
namespace {

using Eigen::Index;
using Eigen::MatrixXd;

[[noreturn]] void fail(DesignError::Kind kind, const std::string& what) {
  throw DesignError(kind, what);
}

std::string fmt(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

std::string modes_text(const Eigen::VectorXcd& modes, double limit) {
  std::ostringstream os;
  os.precision(9);
  bool first = true;
  for (Index i = 0; i < modes.size(); ++i) {
    if (std::abs(modes(i)) < limit) continue;
    os << (first ? "" : ", ") << "z = " << modes(i).real()
       << (modes(i).imag() < 0 ? " - " : " + ") << std::abs(modes(i).imag()) << "i";
    first = false;
  }
  return os.str();
}

bool all_finite(const MatrixXd& M) { return M.allFinite(); }

void check_symmetric(const MatrixXd& M, const char* name) {
  const double scale = std::max(1.0, M.norm());
  if ((M - M.transpose()).norm() > 1e-12 * scale) {
    fail(DesignError::Kind::InvalidInput, std::string("DARE: ") + name + " is not symmetric");
  }
}

// Orthonormal basis of an orthogonal complement of span(V) (V orthonormal, n x r).
MatrixXd complement_basis(const MatrixXd& V, Index n) {
  if (V.cols() == 0) return MatrixXd::Identity(n, n);
  Eigen::HouseholderQR<MatrixXd> qr(V);
  const MatrixXd Qfull = qr.householderQ() * MatrixXd::Identity(n, n);
  return Qfull.rightCols(n - V.cols());
}

}  // namespace

MatrixXd expm(const MatrixXd& A) {
  if (A.rows() != A.cols()) fail(DesignError::Kind::InvalidInput, "expm: matrix is not square");
  if (!all_finite(A)) fail(DesignError::Kind::InvalidInput, "expm: matrix is not finite");
  const Index n = A.rows();
  // Higham (2005), "The scaling and squaring method for the matrix exponential revisited".
  constexpr double theta13 = 5.371920351148152;
  constexpr double b[14] = {64764752532480000.0, 32382376266240000.0, 7771770303897600.0,
                            1187353796428800.0,  129060195264000.0,   10559470521600.0,
                            670442572800.0,      33522128640.0,       1323241920.0,
                            40840800.0,          960960.0,            16380.0,
                            182.0,               1.0};
  const double norm1 = n == 0 ? 0.0 : A.cwiseAbs().colwise().sum().maxCoeff();
  int s = 0;
  if (norm1 > theta13) s = static_cast<int>(std::ceil(std::log2(norm1 / theta13)));
  const MatrixXd X = A * std::ldexp(1.0, -s);  // exact power-of-two scaling
  const MatrixXd I = MatrixXd::Identity(n, n);
  const MatrixXd X2 = X * X;
  const MatrixXd X4 = X2 * X2;
  const MatrixXd X6 = X4 * X2;
  const MatrixXd U =
      X * (X6 * (b[13] * X6 + b[11] * X4 + b[9] * X2) + b[7] * X6 + b[5] * X4 + b[3] * X2 +
           b[1] * I);
  const MatrixXd V = X6 * (b[12] * X6 + b[10] * X4 + b[8] * X2) + b[6] * X6 + b[4] * X4 +
                     b[2] * X2 + b[0] * I;
  MatrixXd E = (V - U).partialPivLu().solve(V + U);
  for (int k = 0; k < s; ++k) E = (E * E).eval();
  return E;
}

ZohModel zoh_discretise(const MatrixXd& A, const MatrixXd& B, double Ts) {
  if (A.rows() != A.cols() || B.rows() != A.rows()) {
    fail(DesignError::Kind::InvalidInput, "zoh_discretise: A must be n x n and B n x m");
  }
  if (!(std::isfinite(Ts) && Ts > 0.0)) {
    fail(DesignError::Kind::InvalidInput, "zoh_discretise: sample period must be finite and > 0");
  }
  const Index n = A.rows();
  const Index m = B.cols();
  MatrixXd M = MatrixXd::Zero(n + m, n + m);
  M.topLeftCorner(n, n) = A * Ts;
  M.topRightCorner(n, m) = B * Ts;
  const MatrixXd E = expm(M);
  return ZohModel{E.topLeftCorner(n, n), E.topRightCorner(n, m)};
}

Eigen::VectorXcd uncontrollable_modes(const MatrixXd& A, const MatrixXd& B, double rel_rank_tol) {
  const Index n = A.rows();
  MatrixXd V(n, 0);
  MatrixXd W = B;
  while (V.cols() < n && W.cols() > 0) {
    const double ref = Eigen::JacobiSVD<MatrixXd>(W).singularValues()(0);
    if (!(ref > 0.0)) break;
    for (int pass = 0; pass < 2 && V.cols() > 0; ++pass) W -= V * (V.transpose() * W);
    const Eigen::JacobiSVD<MatrixXd> svd(W, Eigen::ComputeThinU);
    const Eigen::VectorXd& sv = svd.singularValues();
    Index k = 0;
    while (k < sv.size() && sv(k) > rel_rank_tol * ref) ++k;
    k = std::min(k, n - V.cols());
    if (k == 0) break;
    const MatrixXd Vnew = svd.matrixU().leftCols(k);
    V.conservativeResize(n, V.cols() + k);
    V.rightCols(k) = Vnew;
    W = A * Vnew;
  }
  if (V.cols() == n) return Eigen::VectorXcd(0);
  const MatrixXd Vu = complement_basis(V, n);
  const MatrixXd Au = Vu.transpose() * A * Vu;
  return Eigen::EigenSolver<MatrixXd>(Au, false).eigenvalues();
}

double dare_residual(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R,
                     const MatrixXd& P) {
  const MatrixXd PA = P * A;
  const MatrixXd BtPA = B.transpose() * PA;
  const MatrixXd S = R + B.transpose() * P * B;
  const MatrixXd rhs = A.transpose() * PA - BtPA.transpose() * S.llt().solve(BtPA) + Q;
  const double pn = P.norm();
  return (P - rhs).norm() / (pn > 0.0 ? pn : 1.0);
}

DareSolution solve_dare_sda(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q,
                            const MatrixXd& R, const DareOptions& options) {
  using Kind = DesignError::Kind;
  const Index n = A.rows();
  const Index m = B.cols();
  if (A.cols() != n || B.rows() != n || Q.rows() != n || Q.cols() != n || R.rows() != m ||
      R.cols() != m || n == 0 || m == 0) {
    fail(Kind::InvalidInput, "DARE: inconsistent dimensions (A n x n, B n x m, Q n x n, R m x m)");
  }
  if (!all_finite(A) || !all_finite(B) || !all_finite(Q) || !all_finite(R)) {
    fail(Kind::InvalidInput, "DARE: A, B, Q, R must be finite");
  }
  if (options.max_iterations < 1 || !(options.tolerance > 0.0)) {
    fail(Kind::InvalidInput, "DARE: need max_iterations >= 1 and tolerance > 0");
  }
  check_symmetric(Q, "Q");
  check_symmetric(R, "R");
  const MatrixXd Qs = 0.5 * (Q + Q.transpose());
  const MatrixXd Rs = 0.5 * (R + R.transpose());

  const Eigen::SelfAdjointEigenSolver<MatrixXd> er(Rs);
  if (!(er.eigenvalues().minCoeff() > 0.0)) {
    fail(Kind::InvalidInput, "DARE: R is not positive definite (smallest eigenvalue " +
                                 fmt(er.eigenvalues().minCoeff()) + ")");
  }
  const Eigen::SelfAdjointEigenSolver<MatrixXd> eq(Qs);
  const double qmax = std::max(eq.eigenvalues().cwiseAbs().maxCoeff(), 0.0);
  if (eq.eigenvalues().minCoeff() < -1e-12 * qmax) {
    fail(Kind::InvalidInput, "DARE: Q is not positive semidefinite (smallest eigenvalue " +
                                 fmt(eq.eigenvalues().minCoeff()) + ")");
  }

  // Stabilisability of (A, B) and detectability of (Q^1/2, A).
  const double limit = 1.0 - options.unit_circle_margin;
  const Eigen::VectorXcd unreachable = uncontrollable_modes(A, B, options.rel_rank_tol);
  for (Index i = 0; i < unreachable.size(); ++i) {
    if (std::abs(unreachable(i)) >= limit) {
      fail(Kind::NotStabilisable,
           "DARE: (A, B) is not stabilisable: uncontrollable mode(s) on or outside the unit "
           "circle: " + modes_text(unreachable, limit));
    }
  }
  const Eigen::VectorXd dq = eq.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  const MatrixXd Chalf = dq.asDiagonal() * eq.eigenvectors().transpose();  // Chalf' Chalf = Q
  const Eigen::VectorXcd unseen =
      uncontrollable_modes(A.transpose(), Chalf.transpose(), options.rel_rank_tol);
  for (Index i = 0; i < unseen.size(); ++i) {
    if (std::abs(unseen(i)) >= limit) {
      fail(Kind::NotDetectable,
           "DARE: (Q^1/2, A) is not detectable: mode(s) on or outside the unit circle that the "
           "cost does not see: " + modes_text(unseen, limit));
    }
  }

  // Structure-preserving doubling algorithm (SDA-1).
  const MatrixXd I = MatrixXd::Identity(n, n);
  MatrixXd Ak = A;
  MatrixXd Gk = B * Rs.llt().solve(B.transpose());
  Gk = (0.5 * (Gk + Gk.transpose())).eval();
  MatrixXd Hk = Qs;
  DareSolution sol;
  double change = 0.0;
  for (int k = 1; k <= options.max_iterations; ++k) {
    const Eigen::PartialPivLU<MatrixXd> lu(I + Gk * Hk);
    const MatrixXd WA = lu.solve(Ak);  // (I + G H)^-1 A
    const MatrixXd WG = lu.solve(Gk);  // (I + G H)^-1 G
    MatrixXd Gn = Gk + Ak * WG * Ak.transpose();
    MatrixXd Hn = Hk + Ak.transpose() * Hk * WA;
    MatrixXd An = Ak * WA;
    Gn = (0.5 * (Gn + Gn.transpose())).eval();
    Hn = (0.5 * (Hn + Hn.transpose())).eval();
    if (!Hn.allFinite() || !Gn.allFinite() || !An.allFinite()) {
      fail(Kind::NoConvergence,
           "DARE: SDA diverged (non-finite iterate) at iteration " + std::to_string(k));
    }
    const double hn = Hn.norm();
    change = (Hn - Hk).norm() / (hn > 0.0 ? hn : 1.0);
    Ak = std::move(An);
    Gk = std::move(Gn);
    Hk = std::move(Hn);
    if (change <= options.tolerance) {
      sol.iterations = k;
      sol.last_relative_change = change;
      sol.P = Hk;
      sol.residual = dare_residual(A, B, Qs, Rs, Hk);
      // Backstop: the solution must stabilise the loop.
      const MatrixXd S = Rs + B.transpose() * Hk * B;
      const MatrixXd F = -S.llt().solve(B.transpose() * Hk * A);
      const double rho =
          Eigen::EigenSolver<MatrixXd>(A + B * F, false).eigenvalues().cwiseAbs().maxCoeff();
      if (!(rho < 1.0)) {
        fail(Kind::NoConvergence, "DARE: SDA result does not stabilise the loop (spectral radius " +
                                      fmt(rho) + ")");
      }
      return sol;
    }
  }
  fail(Kind::NoConvergence, "DARE: SDA did not converge in " +
                                std::to_string(options.max_iterations) +
                                " iterations (last relative change " + fmt(change) +
                                "); closed-loop poles on or near the unit circle?");
}

}  // namespace fuelpump::design
