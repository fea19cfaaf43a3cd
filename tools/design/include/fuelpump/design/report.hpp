#pragma once
// Text outputs of the gain-design tool: human summary, bandwidth check, JSON and the
// generated firmware header. All pure functions of (result, spec): the checked-in
// header is regenerated in a test and compared byte for byte.
#include "fuelpump/design/preview_design.hpp"

#include <complex>
#include <string>

namespace fuelpump::design {

// Repository-relative path of the checked-in header and the exact command (run from
// the repository root, as the CMake target regenerate-preview-gains does) that writes it.
inline constexpr char kDefaultHeaderPath[] =
    "firmware/core/generated/fuelpump_preview_gains_default.hpp";
inline constexpr char kDefaultHeaderCommand[] =
    "fuelpump-design --header firmware/core/generated/fuelpump_preview_gains_default.hpp";

// C++ float literal: printf("%.9g") of the float (9 significant digits: exact round
// trip), ".0" appended when that prints an integer ("4" -> "4.0f"), then the 'f'
// suffix. Throws DesignError for non-finite values.
std::string float_literal(float value);

// Shortest decimal text that reads back as the same double (std::to_chars, general).
std::string shortest(double value);

// Equivalent continuous pole of a z-plane eigenvalue: s = ln(z) / Ts (principal log,
// so a negative real z maps to the Nyquist frequency).
struct PoleInfo {
  std::complex<double> z;
  double magnitude = 0.0;  // |z|
  bool deadbeat = false;   // z == 0: no continuous equivalent (s -> -inf)
  std::complex<double> s;  // rad/s
  double fn_hz = 0.0;      // |s| / (2 pi)
  double zeta = 0.0;       // -Re(s) / |s|
  double fd_hz = 0.0;      // |Im(s)| / (2 pi)
};
PoleInfo pole_info(std::complex<double> z, double Ts);

std::string summary_text(const DesignResult& result, const DesignSpec& spec);
std::string bandwidth_text(const DesignResult& result, const DesignSpec& spec);
std::string json_text(const DesignResult& result, const DesignSpec& spec);
std::string header_text(const DesignResult& result, const DesignSpec& spec,
                        const std::string& command);

}  // namespace fuelpump::design
