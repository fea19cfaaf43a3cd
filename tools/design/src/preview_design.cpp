#include "fuelpump/design/preview_design.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <sstream>
#include <string>

namespace fuelpump::design {
namespace {

using Kind = DesignError::Kind;

[[noreturn]] void bad_input(const std::string& what) {
  throw DesignError(Kind::InvalidInput, "preview design: " + what);
}

std::string num(double v) {
  std::ostringstream os;
  os.precision(9);
  os << v;
  return os.str();
}

template <std::size_t N>
void check_weights(const std::array<double, N>& w, const char* name, bool strictly_positive) {
  for (std::size_t i = 0; i < N; ++i) {
    const double x = w[i];
    const std::string where = std::string(name) + "[" + std::to_string(i) + "] = " + num(x);
    if (!std::isfinite(x)) bad_input(where + " is not finite");
    if (strictly_positive && !(x > 0.0)) {
      bad_input(std::string(name) + " must be positive definite (diagonal > 0): " + where);
    }
    if (!strictly_positive && x < 0.0) {
      bad_input(std::string(name) + " must be positive semidefinite (diagonal >= 0): " + where);
    }
  }
}

std::vector<std::complex<double>> sorted_eigenvalues(const Eigen::MatrixXd& M) {
  const Eigen::EigenSolver<Eigen::MatrixXd> es(M, false);
  std::vector<std::complex<double>> ev;
  for (Eigen::Index i = 0; i < es.eigenvalues().size(); ++i) ev.push_back(es.eigenvalues()(i));
  std::sort(ev.begin(), ev.end(), [](const std::complex<double>& a, const std::complex<double>& b) {
    const double ma = std::abs(a);
    const double mb = std::abs(b);
    if (ma != mb) return ma > mb;
    if (a.imag() != b.imag()) return a.imag() > b.imag();
    return a.real() > b.real();
  });
  return ev;
}

}  // namespace

std::size_t preview_steps_of(const DesignSpec& spec) {
  const double Ts = spec.slow_period_s;
  const double ly = spec.preview_s;
  if (!(std::isfinite(Ts) && Ts > 0.0)) {
    bad_input("slow period Ts must be finite and > 0 (got " + num(Ts) + " s)");
  }
  if (!(std::isfinite(ly) && ly >= 0.0)) {
    bad_input("preview length l_y must be finite and >= 0 (got " + num(ly) + " s)");
  }
  const double ratio = ly / Ts;
  const auto cap = static_cast<double>(fuelpump::core::kMaxPreviewSteps);
  if (!(ratio < cap + 0.5)) {
    bad_input("preview l_y / Ts = " + num(ratio) + " rounds to more than kMaxPreviewSteps = " +
              std::to_string(fuelpump::core::kMaxPreviewSteps) + " steps");
  }
  return static_cast<std::size_t>(std::llround(ratio));
}

DesignResult design_preview_servo(const DesignSpec& spec) {
  const std::size_t M = preview_steps_of(spec);
  check_weights(spec.Qe, "Qe", false);
  check_weights(spec.Qz, "Qz", false);
  check_weights(spec.R, "R", true);
  const double Ts = spec.slow_period_s;

  // Continuous linear model of the feedback-linearised drive (paper Eq.(18)).
  Eigen::MatrixXd Ac = Eigen::MatrixXd::Zero(3, 3);
  Ac(1, 2) = 1.0;
  Eigen::MatrixXd Bc = Eigen::MatrixXd::Zero(3, 2);
  Bc(0, 0) = 1.0;
  Bc(2, 1) = 1.0;
  Eigen::Matrix<double, 2, 3> C = Eigen::Matrix<double, 2, 3>::Zero();
  C(0, 0) = 1.0;
  C(1, 1) = 1.0;

  DesignResult r;
  const ZohModel zoh = zoh_discretise(Ac, Bc, Ts);
  r.Phi = zoh.Phi;
  r.Gamma = zoh.Gamma;

  r.A_tilde.setZero();
  r.A_tilde.topLeftCorner<2, 2>().setIdentity();
  r.A_tilde.topRightCorner<2, 3>() = C * r.Phi;
  r.A_tilde.bottomRightCorner<3, 3>() = r.Phi;
  r.B_tilde.topRows<2>() = C * r.Gamma;
  r.B_tilde.bottomRows<3>() = r.Gamma;
  r.G_tilde.setZero();
  r.G_tilde.topRows<2>() = -Eigen::Matrix2d::Identity();

  Eigen::Matrix<double, 5, 1> qd;
  qd << spec.Qe[0], spec.Qe[1], spec.Qz[0], spec.Qz[1], spec.Qz[2];
  const Eigen::MatrixXd Q = qd.asDiagonal();
  const Eigen::MatrixXd R = Eigen::Vector2d(spec.R[0], spec.R[1]).asDiagonal();

  DareSolution sol;
  try {
    sol = solve_dare_sda(r.A_tilde, r.B_tilde, Q, R);
  } catch (const DesignError& e) {
    std::string hint;
    if (e.kind() == Kind::NotDetectable) {
      hint = " (every tracking-error weight Qe must be > 0: an unweighted error integrates "
             "unseen at z = 1)";
    }
    throw DesignError(e.kind(), std::string("preview design: ") + e.what() + hint);
  }
  r.P = sol.P;
  r.iterations = sol.iterations;
  r.riccati_residual = sol.residual;

  const Eigen::Matrix2d S = R + r.B_tilde.transpose() * r.P * r.B_tilde;
  const Eigen::LLT<Eigen::Matrix2d> K(S);  // K = S^-1 applied by solve()
  r.F0 = -K.solve(r.B_tilde.transpose() * r.P * r.A_tilde);
  // The loops are decoupled, so the cross gains are exact zeros; negation makes them -0.
  // Adding +0.0 turns -0 into +0 and leaves every other value bit-identical.
  r.F0 = (r.F0.array() + 0.0).matrix();
  r.closed_loop = r.A_tilde + r.B_tilde * r.F0;

  r.preview_steps = M;
  r.Fp.reserve(M);
  Eigen::Matrix<double, 5, 2> T = r.P * r.G_tilde;  // (xi')^(j-1) P G~, j = 1
  for (std::size_t j = 1; j <= M; ++j) {
    const Eigen::Matrix2d Fj = -K.solve(r.B_tilde.transpose() * T);
    r.Fp.push_back((Fj.array() + 0.0).matrix());  // -0 -> +0, see F0
    T = (r.closed_loop.transpose() * T).eval();
  }

  r.closed_loop_eigenvalues = sorted_eigenvalues(r.closed_loop);
  const auto sub = [&r](std::initializer_list<Eigen::Index> idx) {
    const auto n = static_cast<Eigen::Index>(idx.size());
    Eigen::MatrixXd m(n, n);
    Eigen::Index i = 0;
    for (const Eigen::Index a : idx) {
      Eigen::Index j = 0;
      for (const Eigen::Index b : idx) m(i, j++) = r.closed_loop(a, b);
      ++i;
    }
    return m;
  };
  const Eigen::MatrixXd xc = sub({0, 2});     // e1, dz1
  const Eigen::MatrixXd xs = sub({1, 3, 4});  // e2, dz2, dz3
  r.current_loop_eigenvalues = sorted_eigenvalues(xc);
  r.speed_loop_eigenvalues = sorted_eigenvalues(xs);
  return r;
}

}  // namespace fuelpump::design
