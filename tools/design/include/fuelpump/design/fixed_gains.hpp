#pragma once
// The preview servo's gains as the fixed-point build uses them (issue 10): each gain of
// PreviewGains<float> in the Q format FixedPasmc::configure gives it
// (firmware/core/include/fuelpump/core/fixed_drive.hpp), rounded to nearest from the
// float the firmware header carries, exactly as the fixed drive converts it
// (fixed::from_double<F>), and the closed loop A~ + B~ F0 recomputed with the quantised
// Fe, Fz: its eigenvalues beside the exact design's.
#include <array>
#include <complex>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "fuelpump/design/preview_design.hpp"

namespace fuelpump::design {

// Fractional bits per gain; kNotUsed for a gain the fixed drive does not read: the
// preview's id column Fp[j][r][0] (the id reference is not previewed; pasmc.hpp and
// FixedPasmc read column 1, the speed increments, only).
inline constexpr int kNotUsed = -1;
struct FixedGainFormats {
  std::array<std::array<int, 2>, 2> fe;
  std::array<std::array<int, 3>, 2> fz;
  std::array<std::array<int, 2>, 2> fp;  // the same for every j
};

// The formats of FixedPasmc::configure (fixed_drive.hpp): current row Q19 / Q23 / Q28,
// speed row Q5 / Q9 / Q14, preview Q23 (current row) and Q9 (speed row).
FixedGainFormats fixed_drive_gain_formats();

struct QuantisedGain {
  double exact = 0.0;      // the design's double
  float firmware = 0.0F;   // the float of PreviewGains<float>
  int frac_bits = kNotUsed;
  std::int32_t raw = 0;    // round(firmware 2^F), saturated
  double quantised = 0.0;  // raw 2^-F
  bool saturated = false;
};

struct FixedGainsResult {
  FixedGainFormats formats{};  // those quantise_for_fixed was given
  std::array<std::array<QuantisedGain, 2>, 2> fe;
  std::array<std::array<QuantisedGain, 3>, 2> fz;
  std::vector<std::array<std::array<QuantisedGain, 2>, 2>> fp;  // size M
  Eigen::Matrix<double, 2, 5> F0;  // quantised [Fe | Fz]; unused gains keep the float value
  std::vector<std::complex<double>> closed_loop_eigenvalues;   // of A~ + B~ F0 (quantised)
  std::vector<std::complex<double>> current_loop_eigenvalues;  // e1, dz1
  std::vector<std::complex<double>> speed_loop_eigenvalues;    // e2, dz2, dz3
  double max_eigenvalue_shift = 0.0;  // max |z_quantised - z_exact| over matched pairs
  double spectral_radius = 0.0;       // of the quantised closed loop
  unsigned saturated_gains = 0;       // gains outside their format (must be 0)
};

// Quantises result's gains (through to_firmware_gains<float>) in the given formats.
// Throws DesignError(InvalidInput) for a format outside 0..62.
FixedGainsResult quantise_for_fixed(const DesignResult& result, const DesignSpec& spec,
                                    const FixedGainFormats& formats);

// Text report: every used gain (exact, Q format, raw, quantised, relative error) and
// the eigenvalues, exact beside quantised.
std::string fixed_gains_text(const DesignResult& result, const FixedGainsResult& q, const DesignSpec& spec);
// JSON object (no trailing newline) for --json.
std::string fixed_gains_json(const DesignResult& result, const FixedGainsResult& q);
// A C++ header of the raw integers and their formats (namespace
// fuelpump::core::generated, kPreviewGainsFixedDefault): every gain the fixed drive
// reads, all kMaxPreviewSteps preview rows (raw 0 beyond M, as configure() gives them),
// and in its comment the closed-loop eigenvalues with these gains beside the exact ones.
std::string fixed_header_text(const DesignResult& result, const FixedGainsResult& q, const DesignSpec& spec,
                              const std::string& command_line);

// The checked-in fixed-point header, and the command (from the repository root, as the
// CMake target regenerate-preview-gains runs it) that writes it.
inline constexpr char kDefaultFixedHeaderPath[] =
    "firmware/core/generated/fuelpump_preview_gains_fixed_default.hpp";
inline constexpr char kDefaultFixedHeaderCommand[] =
    "fuelpump-design --fixed-header firmware/core/generated/fuelpump_preview_gains_fixed_default.hpp";

}  // namespace fuelpump::design
