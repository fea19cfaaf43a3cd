#include "fuelpump/design/fixed_gains.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

#include <Eigen/Eigenvalues>

#include "fuelpump/core/fixed/fixed_float.hpp"

namespace fuelpump::design {
namespace {

namespace fx = fuelpump::core::fixed;

// fx::from_double<F> for a run-time F: the fixed drive's own conversion (round to
// nearest, ties away, saturate and count), not a re-implementation.
using Converter = std::int32_t (*)(double, fx::SatCounter&);
template <std::size_t... F>
constexpr std::array<Converter, sizeof...(F)> make_converters(std::index_sequence<F...>) {
  return {{+[](double x, fx::SatCounter& c) { return fx::from_double<static_cast<int>(F)>(x, c).raw(); }...}};
}
constexpr auto kConverters = make_converters(std::make_index_sequence<63>{});

QuantisedGain quantise(double exact, float firmware, int frac_bits) {
  QuantisedGain g;
  g.exact = exact;
  g.firmware = firmware;
  g.frac_bits = frac_bits;
  if (frac_bits == kNotUsed) {
    g.quantised = static_cast<double>(firmware);
    return g;
  }
  if (frac_bits < 0 || frac_bits > 62) {
    throw DesignError(DesignError::Kind::InvalidInput,
                      "quantise_for_fixed: fractional bits " + std::to_string(frac_bits) + " outside 0..62");
  }
  fx::SatCounter c{};
  g.raw = kConverters[static_cast<std::size_t>(frac_bits)](static_cast<double>(firmware), c);
  g.saturated = !c.clean();
  g.quantised = std::ldexp(static_cast<double>(g.raw), -frac_bits);
  return g;
}

// The order of design_preview_servo: |z| descending, then Im, then Re descending.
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

Eigen::MatrixXd sub(const Eigen::MatrixXd& m, std::initializer_list<Eigen::Index> idx) {
  const auto n = static_cast<Eigen::Index>(idx.size());
  Eigen::MatrixXd s(n, n);
  Eigen::Index i = 0;
  for (const Eigen::Index a : idx) {
    Eigen::Index j = 0;
    for (const Eigen::Index b : idx) s(i, j++) = m(a, b);
    ++i;
  }
  return s;
}

// Largest distance from an eigenvalue of `a` to the nearest one of `b` (both ways).
double max_shift(const std::vector<std::complex<double>>& a, const std::vector<std::complex<double>>& b) {
  double worst = 0.0;
  for (const auto* from : {&a, &b}) {
    const auto& to = from == &a ? b : a;
    for (const auto& z : *from) {
      double best = INFINITY;
      for (const auto& w : to) best = std::min(best, std::abs(z - w));
      worst = std::max(worst, best);
    }
  }
  return worst;
}

std::string num(double x, const char* fmt = "%.9g") {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, x);
  return buf;
}

std::string complex_str(std::complex<double> z) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%.12f%+.12fi", z.real(), z.imag());
  return buf;
}

}  // namespace

FixedGainFormats fixed_drive_gain_formats() {
  FixedGainFormats f{};
  f.fe = {{{19, 23}, {5, 9}}};
  f.fz = {{{19, 23, 28}, {5, 9, 14}}};
  f.fp = {{{kNotUsed, 23}, {kNotUsed, 9}}};
  return f;
}

FixedGainsResult quantise_for_fixed(const DesignResult& result, const DesignSpec& spec,
                                    const FixedGainFormats& formats) {
  const fuelpump::core::PreviewGains<float> pg = to_firmware_gains<float>(result, spec);
  FixedGainsResult q;
  q.formats = formats;
  for (std::size_t r = 0; r < 2; ++r) {
    const auto er = static_cast<Eigen::Index>(r);
    for (std::size_t c = 0; c < 2; ++c) {
      q.fe[r][c] = quantise(result.F0(er, static_cast<Eigen::Index>(c)), pg.Fe[r][c], formats.fe[r][c]);
      q.F0(er, static_cast<Eigen::Index>(c)) = q.fe[r][c].quantised;
    }
    for (std::size_t c = 0; c < 3; ++c) {
      q.fz[r][c] = quantise(result.F0(er, static_cast<Eigen::Index>(2 + c)), pg.Fz[r][c], formats.fz[r][c]);
      q.F0(er, static_cast<Eigen::Index>(2 + c)) = q.fz[r][c].quantised;
    }
  }
  q.fp.resize(result.preview_steps);
  for (std::size_t j = 0; j < result.preview_steps; ++j) {
    for (std::size_t r = 0; r < 2; ++r) {
      for (std::size_t c = 0; c < 2; ++c) {
        q.fp[j][r][c] = quantise(result.Fp[j](static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)),
                                 pg.Fp[j][r][c], formats.fp[r][c]);
      }
    }
  }
  const auto count = [&q](const QuantisedGain& g) { q.saturated_gains += g.saturated ? 1U : 0U; };
  for (const auto& row : q.fe) std::for_each(row.begin(), row.end(), count);
  for (const auto& row : q.fz) std::for_each(row.begin(), row.end(), count);
  for (const auto& m : q.fp)
    for (const auto& row : m) std::for_each(row.begin(), row.end(), count);

  const Eigen::Matrix<double, 5, 5> xi = result.A_tilde + result.B_tilde * q.F0;
  q.closed_loop_eigenvalues = sorted_eigenvalues(xi);
  q.current_loop_eigenvalues = sorted_eigenvalues(sub(xi, {0, 2}));
  q.speed_loop_eigenvalues = sorted_eigenvalues(sub(xi, {1, 3, 4}));
  q.max_eigenvalue_shift = max_shift(result.closed_loop_eigenvalues, q.closed_loop_eigenvalues);
  for (const auto& z : q.closed_loop_eigenvalues) q.spectral_radius = std::max(q.spectral_radius, std::abs(z));
  return q;
}

std::string fixed_gains_text(const DesignResult& result, const FixedGainsResult& q, const DesignSpec& spec) {
  std::string s = "fixed-point gains (the Q formats of FixedPasmc::configure, fixed_drive.hpp; from the firmware floats,"
                  " round to nearest):\n";
  char buf[256];
  std::snprintf(buf, sizeof buf, "  %-12s %18s %5s %12s %18s %10s\n", "gain", "exact", "Q", "raw", "quantised",
                "rel. error");
  s += buf;
  const auto row = [&s, &buf](const std::string& name, const QuantisedGain& g) {
    if (g.frac_bits == kNotUsed) return;
    const double rel = g.exact != 0.0 ? (g.quantised - g.exact) / g.exact : g.quantised;
    std::snprintf(buf, sizeof buf, "  %-12s %18.9g %5d %12ld %18.9g %10.2e%s\n", name.c_str(), g.exact, g.frac_bits,
                  static_cast<long>(g.raw), g.quantised, rel, g.saturated ? "  SATURATED" : "");
    s += buf;
  };
  for (std::size_t r = 0; r < 2; ++r)
    for (std::size_t c = 0; c < 2; ++c) row("Fe[" + std::to_string(r) + "][" + std::to_string(c) + "]", q.fe[r][c]);
  for (std::size_t r = 0; r < 2; ++r)
    for (std::size_t c = 0; c < 3; ++c) row("Fz[" + std::to_string(r) + "][" + std::to_string(c) + "]", q.fz[r][c]);
  for (std::size_t j = 0; j < q.fp.size(); ++j)
    for (std::size_t r = 0; r < 2; ++r)
      for (std::size_t c = 0; c < 2; ++c)
        row("Fp[" + std::to_string(j) + "][" + std::to_string(r) + "][" + std::to_string(c) + "]", q.fp[j][r][c]);
  s += "  closed-loop eigenvalues of A~ + B~ F0, exact | with the quantised Fe, Fz:\n";
  const auto pair_rows = [&s](const char* loop, const std::vector<std::complex<double>>& a,
                              const std::vector<std::complex<double>>& b) {
    for (std::size_t i = 0; i < a.size() && i < b.size(); ++i) {
      s += std::string("    ") + loop + "  " + complex_str(a[i]) + "  |  " + complex_str(b[i]) +
           "   |dz| = " + num(std::abs(a[i] - b[i]), "%.3g") + "\n";
    }
  };
  pair_rows("current", result.current_loop_eigenvalues, q.current_loop_eigenvalues);
  pair_rows("speed  ", result.speed_loop_eigenvalues, q.speed_loop_eigenvalues);
  s += "  max eigenvalue shift " + num(q.max_eigenvalue_shift, "%.3g") + ", spectral radius " +
       num(q.spectral_radius, "%.12f") + (q.spectral_radius < 1.0 ? " (stable)" : " (NOT STABLE)") +
       ", gains saturated: " + std::to_string(q.saturated_gains) + " (Ts = " + num(spec.slow_period_s, "%g") +
       " s)\n";
  return s;
}

std::string fixed_gains_json(const DesignResult& result, const FixedGainsResult& q) {
  std::string s = "{\"max_eigenvalue_shift\": " + num(q.max_eigenvalue_shift, "%.17g") +
                  ", \"spectral_radius\": " + num(q.spectral_radius, "%.17g") +
                  ", \"saturated_gains\": " + std::to_string(q.saturated_gains) + ", \"gains\": [";
  bool first = true;
  const auto item = [&s, &first](const std::string& name, const QuantisedGain& g) {
    if (g.frac_bits == kNotUsed) return;
    s += std::string(first ? "" : ", ") + "{\"name\": \"" + name + "\", \"exact\": " + num(g.exact, "%.17g") +
         ", \"frac_bits\": " + std::to_string(g.frac_bits) + ", \"raw\": " + std::to_string(g.raw) +
         ", \"quantised\": " + num(g.quantised, "%.17g") + "}";
    first = false;
  };
  for (std::size_t r = 0; r < 2; ++r)
    for (std::size_t c = 0; c < 2; ++c) item("Fe[" + std::to_string(r) + "][" + std::to_string(c) + "]", q.fe[r][c]);
  for (std::size_t r = 0; r < 2; ++r)
    for (std::size_t c = 0; c < 3; ++c) item("Fz[" + std::to_string(r) + "][" + std::to_string(c) + "]", q.fz[r][c]);
  for (std::size_t j = 0; j < q.fp.size(); ++j)
    for (std::size_t r = 0; r < 2; ++r)
      for (std::size_t c = 0; c < 2; ++c)
        item("Fp[" + std::to_string(j) + "][" + std::to_string(r) + "][" + std::to_string(c) + "]", q.fp[j][r][c]);
  s += "], \"closed_loop_eigenvalues\": [";
  for (std::size_t i = 0; i < q.closed_loop_eigenvalues.size(); ++i) {
    const auto& z = q.closed_loop_eigenvalues[i];
    const auto& e = result.closed_loop_eigenvalues[i];
    s += std::string(i ? ", " : "") + "{\"exact\": [" + num(e.real(), "%.17g") + ", " + num(e.imag(), "%.17g") +
         "], \"quantised\": [" + num(z.real(), "%.17g") + ", " + num(z.imag(), "%.17g") + "]}";
  }
  s += "]}";
  return s;
}

std::string fixed_header_text(const DesignResult& result, const FixedGainsResult& q, const DesignSpec& spec,
                              const std::string& command_line) {
  // An int32 literal: INT32_MIN has none (the minus applies to 2147483648, a long).
  const auto int_literal = [](std::int32_t v) {
    return v == INT32_MIN ? std::string("-2147483647 - 1") : std::to_string(v);
  };
  const auto g = [&int_literal](const QuantisedGain& x) {
    return "{" + int_literal(x.frac_bits == kNotUsed ? 0 : x.raw) + ", " + std::to_string(x.frac_bits) + "}";
  };
  // beyond M: what configure() converts (the float header's zeros), in the same formats
  const auto zero = [](int frac_bits) {
    QuantisedGain z;
    z.frac_bits = frac_bits;
    return z;
  };
  std::string s = "// GENERATED by tools/design (fuelpump-design). Do not edit by hand.\n//\n";
  s += "// Command (from the repository root): " + command_line + "\n";
  s += "// Regenerate: cmake --build <build-dir> --target regenerate-preview-gains\n";
  s += "// tests/design regenerates this text from the defaults and compares it byte for byte, and\n"
       "// checks every raw value and format against FixedPasmc::configure (fixed_drive.hpp) of\n"
       "// fuelpump_preview_gains_default.hpp: these are the integers the fixed build runs.\n//\n";
  s += "// The preview servo's gains for the fixed-point build: value = raw * 2^-frac_bits, rounded\n"
       "// to nearest from the float gains (fixed::from_double); frac_bits -1: not read by the drive.\n";
  s += "//   Ts = " + num(spec.slow_period_s, "%g") + " s, M = " + std::to_string(result.preview_steps) +
       " preview steps, gains saturated: " + std::to_string(q.saturated_gains) + "\n";
  s += "//   Closed-loop eigenvalues of A~ + B~ F0, exact | with these Fe, Fz:\n";
  const auto rows = [&s](const char* loop, const std::vector<std::complex<double>>& a,
                         const std::vector<std::complex<double>>& b) {
    for (std::size_t i = 0; i < a.size() && i < b.size(); ++i) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "//     %-7s z = %.9f%+.9fi | %.9f%+.9fi\n", loop, a[i].real(), a[i].imag(),
                    b[i].real(), b[i].imag());
      s += buf;
    }
  };
  rows("current", result.current_loop_eigenvalues, q.current_loop_eigenvalues);
  rows("speed", result.speed_loop_eigenvalues, q.speed_loop_eigenvalues);
  // 2 significant digits: the shift is ~1e-7, far above the rounding noise of the solver
  s += "//   largest eigenvalue shift " + num(q.max_eigenvalue_shift, "%.1e") + ", spectral radius " +
       num(q.spectral_radius, "%.6f") + "\n";
  s += "#pragma once\n#include <cstddef>\n#include <cstdint>\n\n#include \"fuelpump/core/preview_gains.hpp\"\n\n"
       "namespace fuelpump::core::generated {\n\n"
       "struct FixedGain {\n  std::int32_t raw;\n  int frac_bits;\n};\n\n"
       "struct PreviewGainsFixed {\n  double slow_period_s;\n  std::size_t preview_steps;\n"
       "  FixedGain Fe[2][2];\n  FixedGain Fz[2][3];\n  FixedGain Fp[kMaxPreviewSteps][2][2];\n};\n\n"
       "inline constexpr PreviewGainsFixed kPreviewGainsFixedDefault{\n";
  s += "    " + num(spec.slow_period_s, "%.17g") + ",  // slow_period_s\n    " +
       std::to_string(result.preview_steps) + ",  // preview_steps\n";
  s += "    {{" + g(q.fe[0][0]) + ", " + g(q.fe[0][1]) + "}, {" + g(q.fe[1][0]) + ", " + g(q.fe[1][1]) + "}},  // Fe\n";
  s += "    {{" + g(q.fz[0][0]) + ", " + g(q.fz[0][1]) + ", " + g(q.fz[0][2]) + "}, {" + g(q.fz[1][0]) + ", " +
       g(q.fz[1][1]) + ", " + g(q.fz[1][2]) + "}},  // Fz\n    {  // Fp[j][row][col]\n";
  for (std::size_t j = 0; j < fuelpump::core::kMaxPreviewSteps; ++j) {
    std::array<std::array<QuantisedGain, 2>, 2> m{};
    for (std::size_t r = 0; r < 2; ++r)
      for (std::size_t c = 0; c < 2; ++c) m[r][c] = j < q.fp.size() ? q.fp[j][r][c] : zero(q.formats.fp[r][c]);
    s += "     {{" + g(m[0][0]) + ", " + g(m[0][1]) + "}, {" + g(m[1][0]) + ", " + g(m[1][1]) + "}},\n";
  }
  s += "    }};\n\n}  // namespace fuelpump::core::generated\n";
  return s;
}

}  // namespace fuelpump::design
