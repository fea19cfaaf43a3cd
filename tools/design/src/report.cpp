#include "fuelpump/design/report.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <system_error>
#include <vector>

namespace fuelpump::design {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::string printf1(const char* format, double v) {
  char buf[64];
  const int n = std::snprintf(buf, sizeof buf, format, v);
  return std::string(buf, static_cast<std::size_t>(n > 0 ? n : 0));
}

// Fixed-width text of a double for tables; exact zero of either sign prints as 0.
std::string g(double v, const char* format = "%.6g") {
  if (v == 0.0) v = 0.0;
  return printf1(format, v);
}

std::string complex_text(std::complex<double> z) {
  std::string s = g(z.real());
  if (z.imag() != 0.0) s += (z.imag() < 0 ? " - " : " + ") + g(std::abs(z.imag())) + "i";
  return s;
}

std::string json_number(double v) { return std::isfinite(v) ? shortest(v) : "null"; }

template <class Derived>
std::string json_matrix(const Eigen::MatrixBase<Derived>& M) {
  std::string s = "[";
  for (Eigen::Index r = 0; r < M.rows(); ++r) {
    s += (r ? ", [" : "[");
    for (Eigen::Index c = 0; c < M.cols(); ++c) {
      s += (c ? ", " : "") + json_number(M(r, c));
    }
    s += "]";
  }
  return s + "]";
}

template <std::size_t N>
std::string list(const std::array<double, N>& a, const char* sep = ", ") {
  std::string s;
  for (std::size_t i = 0; i < N; ++i) s += (i ? sep : "") + shortest(a[i]);
  return s;
}

template <class Derived>
std::string matrix_rows_text(const std::string& name, const Eigen::MatrixBase<Derived>& M) {
  std::string s;
  const std::string lead = "  " + name + " = ";
  for (Eigen::Index r = 0; r < M.rows(); ++r) {
    s += r ? std::string(lead.size(), ' ') : lead;
    s += "[";
    for (Eigen::Index c = 0; c < M.cols(); ++c) s += (c ? ", " : "") + g(M(r, c), "%.9g");
    s += "]\n";
  }
  return s;
}

std::string pole_row(const char* loop, std::complex<double> z, double Ts) {
  const PoleInfo p = pole_info(z, Ts);
  char buf[256];
  if (p.deadbeat) {
    std::snprintf(buf, sizeof buf, "    %-8s z = %-26s |z| = %-10s deadbeat (no continuous equivalent)\n",
                  loop, complex_text(z).c_str(), g(p.magnitude, "%.4g").c_str());
  } else {
    std::snprintf(buf, sizeof buf,
                  "    %-8s z = %-26s |z| = %-10s f_n = %-10s Hz  zeta = %-8s f_d = %s Hz\n", loop,
                  complex_text(z).c_str(), g(p.magnitude, "%.4g").c_str(),
                  g(p.fn_hz, "%.5g").c_str(), g(p.zeta, "%.4f").c_str(),
                  g(p.fd_hz, "%.5g").c_str());
  }
  return buf;
}

std::string eigen_lines(const DesignResult& r, double Ts) {
  std::string s;
  for (const auto& z : r.current_loop_eigenvalues) s += pole_row("current", z, Ts);
  for (const auto& z : r.speed_loop_eigenvalues) s += pole_row("speed", z, Ts);
  return s;
}

std::string weights_lines(const DesignSpec& spec, const char* prefix) {
  std::string s;
  s += std::string(prefix) + "Qe = diag(" + list(spec.Qe) +
       ")  on e  = [id A, omega rad/s]\n";
  s += std::string(prefix) + "Qz = diag(" + list(spec.Qz) +
       ")  on dz = [A, rad/s, rad/s^2] per step\n";
  s += std::string(prefix) + "R  = diag(" + list(spec.R) +
       ")  on dv = [A/s, rad/s^3] per step\n";
  return s;
}

std::string residual_header_text(double residual) {
  // The residual is rounding noise; a bound keeps the checked-in text reproducible.
  if (residual < 1e-12) return "< 1e-12";
  return printf1("%.3e", residual);
}

}  // namespace

std::string shortest(double value) {
  if (value == 0.0) return std::signbit(value) ? "-0" : "0";
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, value, std::chars_format::general);
  if (res.ec != std::errc()) return "nan";
  return std::string(buf, res.ptr);
}

std::string float_literal(float value) {
  if (!std::isfinite(value)) {
    throw DesignError(DesignError::Kind::InvalidInput, "float_literal: non-finite gain");
  }
  std::string s = printf1("%.9g", static_cast<double>(value));
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s + "f";
}

PoleInfo pole_info(std::complex<double> z, double Ts) {
  PoleInfo p;
  p.z = z;
  p.magnitude = std::abs(z);
  if (p.magnitude == 0.0) {
    p.deadbeat = true;
    p.fn_hz = INFINITY;
    p.zeta = 1.0;
    return p;
  }
  p.s = std::log(z) / Ts;
  const double wn = std::abs(p.s);
  p.fn_hz = wn / (2.0 * kPi);
  p.zeta = wn > 0.0 ? -p.s.real() / wn : 1.0;
  p.fd_hz = std::abs(p.s.imag()) / (2.0 * kPi);
  return p;
}

std::string summary_text(const DesignResult& r, const DesignSpec& spec) {
  std::string s;
  s += "fuelpump-design: discrete preview LQ servo, DARE by structure-preserving doubling (SDA)\n";
  s += "  Ts = " + shortest(spec.slow_period_s) + " s (" + g(1.0 / spec.slow_period_s, "%.9g") +
       " Hz), preview l_y = " + shortest(spec.preview_s) + " s -> M = " +
       std::to_string(r.preview_steps) + " steps\n";
  s += weights_lines(spec, "  ");
  s += "  Riccati residual (relative, Frobenius): " + printf1("%.3e", r.riccati_residual) + "\n";
  s += "  SDA iterations: " + std::to_string(r.iterations) + "\n";
  s += "  closed-loop eigenvalues of A~ + B~ F0 (z-plane):\n";
  for (const auto& z : r.closed_loop_eigenvalues) {
    s += "    " + complex_text(z) + "   |z| = " + g(std::abs(z), "%.6g") + "\n";
  }
  s += "  gains (dv = Fe e + Fz dz + sum_j Fp[j-1] dyd(k+j)):\n";
  s += matrix_rows_text("Fe", r.Fe());
  s += matrix_rows_text("Fz", r.Fz());
  for (std::size_t j = 0; j < r.Fp.size(); ++j) {
    s += matrix_rows_text("Fp[" + std::to_string(j) + "]", r.Fp[j]);
  }
  return s;
}

std::string bandwidth_text(const DesignResult& r, const DesignSpec& spec) {
  std::string s;
  s += "bandwidth check: closed-loop poles, z-plane and s = ln(z)/Ts (Ts = " +
       shortest(spec.slow_period_s) + " s, Nyquist " + g(0.5 / spec.slow_period_s, "%.6g") +
       " Hz)\n";
  s += eigen_lines(r, spec.slow_period_s);
  s += "  f_n natural frequency, zeta damping, f_d damped frequency. A negative real z is a\n"
       "  mode alternating every step (f_d = Nyquist).\n";
  return s;
}

std::string json_text(const DesignResult& r, const DesignSpec& spec) {
  std::ostringstream o;
  o << "{\n";
  o << "  \"tool\": \"fuelpump-design\",\n";
  o << "  \"riccati_solver\": \"structure-preserving doubling algorithm (SDA)\",\n";
  o << "  \"slow_period_s\": " << json_number(spec.slow_period_s) << ",\n";
  o << "  \"preview_s\": " << json_number(spec.preview_s) << ",\n";
  o << "  \"preview_steps\": " << r.preview_steps << ",\n";
  o << "  \"weights\": {\"Qe\": [" << list(spec.Qe) << "], \"Qz\": [" << list(spec.Qz)
    << "], \"R\": [" << list(spec.R) << "]},\n";
  o << "  \"riccati_residual\": " << json_number(r.riccati_residual) << ",\n";
  o << "  \"iterations\": " << r.iterations << ",\n";
  o << "  \"closed_loop_eigenvalues\": [";
  bool first = true;
  const auto poles = [&](const std::vector<std::complex<double>>& ev, const char* loop) {
    for (const auto& z : ev) {
      const PoleInfo p = pole_info(z, spec.slow_period_s);
      o << (first ? "\n" : ",\n") << "    {\"loop\": \"" << loop << "\", \"re\": "
        << json_number(z.real()) << ", \"im\": " << json_number(z.imag())
        << ", \"abs\": " << json_number(p.magnitude) << ", \"fn_hz\": " << json_number(p.fn_hz)
        << ", \"zeta\": " << json_number(p.zeta) << ", \"fd_hz\": " << json_number(p.fd_hz)
        << "}";
      first = false;
    }
  };
  poles(r.current_loop_eigenvalues, "current");
  poles(r.speed_loop_eigenvalues, "speed");
  o << "\n  ],\n";
  o << "  \"Fe\": " << json_matrix(r.Fe()) << ",\n";
  o << "  \"Fz\": " << json_matrix(r.Fz()) << ",\n";
  o << "  \"Fp\": [";
  for (std::size_t j = 0; j < r.Fp.size(); ++j) o << (j ? ", " : "") << json_matrix(r.Fp[j]);
  o << "],\n";
  o << "  \"P\": " << json_matrix(r.P) << "\n";
  o << "}\n";
  return o.str();
}

std::string header_text(const DesignResult& r, const DesignSpec& spec, const std::string& command) {
  const fuelpump::core::PreviewGains<float> gf = to_firmware_gains<float>(r, spec);
  const auto row = [](const float* v, std::size_t n) {
    std::string s = "{";
    for (std::size_t i = 0; i < n; ++i) s += (i ? ", " : "") + float_literal(v[i]);
    return s + "}";
  };
  std::string s;
  s += "// GENERATED by tools/design (fuelpump-design). Do not edit by hand.\n";
  s += "//\n";
  s += "// Command (from the repository root): " + command + "\n";
  s += "// Regenerate: cmake --build <build-dir> --target regenerate-preview-gains\n";
  s += "// tests/design regenerates this text from the defaults and compares it byte for byte.\n";
  s += "//\n";
  s += "// Discrete preview LQ servo (incremental form), DARE by structure-preserving doubling.\n";
  s += "//   Ts = " + shortest(spec.slow_period_s) + " s (" + g(1.0 / spec.slow_period_s, "%.9g") +
       " Hz), preview l_y = " + shortest(spec.preview_s) + " s -> M = " +
       std::to_string(r.preview_steps) + " steps\n";
  s += weights_lines(spec, "//   ");
  s += "//   Riccati residual (relative, Frobenius): " + residual_header_text(r.riccati_residual) +
       ", SDA iterations: " + std::to_string(r.iterations) + "\n";
  s += "//   Closed-loop eigenvalues of A~ + B~ F0:\n";
  for (const auto* ev : {&r.current_loop_eigenvalues, &r.speed_loop_eigenvalues}) {
    const char* loop = ev == &r.current_loop_eigenvalues ? "current" : "speed";
    for (const auto& z : *ev) {
      const PoleInfo p = pole_info(z, spec.slow_period_s);
      s += std::string("//     ") + loop + ": z = " + complex_text(z) +
           ", |z| = " + g(p.magnitude, "%.4g");
      if (p.deadbeat) {
        s += ", deadbeat\n";
      } else {
        s += ", f_n = " + g(p.fn_hz, "%.4g") + " Hz, zeta = " + g(p.zeta, "%.3f") + "\n";
      }
    }
  }
  s += "// Law: dv(k) = Fe e(k) + Fz dz(k) + sum_{j=1..M} Fp[j-1] dyd(k+j), v(k) = v(k-1) + dv(k)\n";
  s += "#pragma once\n";
  s += "#include \"fuelpump/core/preview_gains.hpp\"\n";
  s += "\n";
  s += "namespace fuelpump::core::generated {\n";
  s += "\n";
  s += "inline constexpr PreviewGains<float> kPreviewGainsDefault = {\n";
  s += "    " + float_literal(gf.slow_period_s) + ",  // slow_period_s\n";
  s += "    " + std::to_string(gf.preview_steps) + "u,  // preview_steps\n";
  s += "    {" + row(gf.Fe[0], 2) + ", " + row(gf.Fe[1], 2) + "},  // Fe\n";
  s += "    {" + row(gf.Fz[0], 3) + ", " + row(gf.Fz[1], 3) + "},  // Fz\n";
  s += "    {\n";
  for (std::size_t j = 0; j < fuelpump::core::kMaxPreviewSteps; ++j) {
    s += "        {" + row(gf.Fp[j][0], 2) + ", " + row(gf.Fp[j][1], 2) + "},  // Fp[" +
         std::to_string(j) + "]" +
         (j < gf.preview_steps ? " on dyd(k+" + std::to_string(j + 1) + ")" : " unused") + "\n";
  }
  s += "    },\n";
  s += "};\n";
  s += "\n";
  s += "static_assert(kPreviewGainsDefault.preview_steps <= kMaxPreviewSteps);\n";
  s += "\n";
  s += "}  // namespace fuelpump::core::generated\n";
  return s;
}

}  // namespace fuelpump::design
