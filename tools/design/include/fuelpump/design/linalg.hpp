#pragma once
// Dense linear-algebra building blocks of the gain-design tool (host only, double):
//  - matrix exponential (Pade 13 with scaling and squaring, Higham 2005),
//  - exact zero-order-hold discretisation through the augmented exponential,
//  - stabilisability / detectability tests on orthonormal Krylov bases,
//  - the discrete algebraic Riccati equation (DARE) solved by the
//    structure-preserving doubling algorithm (SDA).
#include <Eigen/Dense>

#include <stdexcept>
#include <string>

namespace fuelpump::design {

// Every failure of the design tool is one of these; kind() says which.
class DesignError : public std::runtime_error {
 public:
  enum class Kind {
    InvalidInput,     // bad period / preview / weights / dimensions
    NotStabilisable,  // (A, B) has an uncontrollable mode with |z| >= 1
    NotDetectable,    // (Q^1/2, A) has an unobservable mode with |z| >= 1
    NoConvergence,    // SDA did not converge within the iteration cap
  };
  DesignError(Kind kind, const std::string& what) : std::runtime_error(what), kind_(kind) {}
  [[nodiscard]] Kind kind() const noexcept { return kind_; }

 private:
  Kind kind_;
};

// exp(A) by the [13/13] Pade approximant with scaling and squaring.
Eigen::MatrixXd expm(const Eigen::MatrixXd& A);

// x(k+1) = Phi x(k) + Gamma u(k): exact ZOH sampling of dx/dt = A x + B u with
// period Ts, from expm([[A, B], [0, 0]] Ts) = [[Phi, Gamma], [0, I]].
struct ZohModel {
  Eigen::MatrixXd Phi;
  Eigen::MatrixXd Gamma;
};
ZohModel zoh_discretise(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, double Ts);

// Eigenvalues of A restricted to the uncontrollable part of (A, B), i.e. of
// Vu' A Vu where Vu is an orthonormal basis of the orthogonal complement of the
// controllable subspace. Empty if (A, B) is controllable. A new Krylov direction
// counts when its singular value exceeds rel_rank_tol times the norm of the block
// it came from. Detectability of (C, A) is uncontrollable_modes(A', C').
Eigen::VectorXcd uncontrollable_modes(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                      double rel_rank_tol = 1e-12);

struct DareOptions {
  int max_iterations = 64;           // SDA converges quadratically; 64 doublings = rho^(2^64)
  double tolerance = 1e-14;          // stop when ||H(k+1) - H(k)||_F <= tol * ||H(k+1)||_F
  double unit_circle_margin = 1e-6;  // an unreachable / unseen mode must have |z| < 1 - margin
  double rel_rank_tol = 1e-12;       // see uncontrollable_modes
};

struct DareSolution {
  Eigen::MatrixXd P;        // stabilising solution
  int iterations = 0;       // SDA doubling steps taken
  double last_relative_change = 0.0;
  double residual = 0.0;    // dare_residual(A, B, Q, R, P)
};

// Stabilising solution of
//   P = A'PA - A'PB (R + B'PB)^-1 B'PA + Q,   Q = Q' >= 0, R = R' > 0,
// by the structure-preserving doubling algorithm (Chu, Fan, Lin 2005):
//   G0 = B R^-1 B', H0 = Q, A0 = A, W = I + Gk Hk,
//   A(k+1) = Ak W^-1 Ak,  G(k+1) = Gk + Ak W^-1 Gk Ak',  H(k+1) = Hk + Ak' Hk W^-1 Ak,
// with Hk -> P quadratically. Checks stabilisability of (A, B) and detectability of
// (Q^1/2, A) first and throws DesignError with the matching kind.
DareSolution solve_dare_sda(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                            const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                            const DareOptions& options = {});

// ||P - (A'PA - A'PB (R + B'PB)^-1 B'PA + Q)||_F / ||P||_F.
double dare_residual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                     const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                     const Eigen::MatrixXd& P);

}  // namespace fuelpump::design
