// The checked-in fixed-point gain header is (a) a pure function of the default design
// and (b) exactly what the fixed drive runs: every raw gain and Q format in it equals
// what FixedPasmc::configure makes of the float header (fixed_drive.hpp). So the
// eigenvalues fuelpump-design --fixed reports are those of the gains the build runs.
#include "fuelpump/core/fixed_drive.hpp"
#include "fuelpump/design/fixed_gains.hpp"
#include "fuelpump/design/preview_design.hpp"
#include "fuelpump_preview_gains_default.hpp"        // checked in, via fuelpump_core
#include "fuelpump_preview_gains_fixed_default.hpp"  // checked in, via fuelpump_core

#include <gtest/gtest.h>

#include "text_compare.hpp"

#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

namespace fc = fuelpump::core;
namespace fd = fuelpump::design;

namespace {

using fuelpump::design::test::first_difference;
using fuelpump::design::test::read_file;

std::string expected_text() {
  const fd::DesignSpec spec;
  const fd::DesignResult r = fd::design_preview_servo(spec);
  return fd::fixed_header_text(r, fd::quantise_for_fixed(r, spec, fd::fixed_drive_gain_formats()), spec,
                               fd::kDefaultFixedHeaderCommand);
}

const fc::generated::FixedGain& header_gain(const char* matrix, std::size_t j, std::size_t r, std::size_t c) {
  const auto& h = fc::generated::kPreviewGainsFixedDefault;
  if (std::strcmp(matrix, "Fe") == 0) return h.Fe[r][c];
  if (std::strcmp(matrix, "Fz") == 0) return h.Fz[r][c];
  return h.Fp[j][r][c];
}

}  // namespace

TEST(GeneratedFixedHeader, CheckedInHeaderIsNotStale) {
  const std::string actual = read_file(FUELPUMP_GENERATED_FIXED_HEADER_PATH);
  ASSERT_FALSE(actual.empty()) << "cannot read " << fd::kDefaultFixedHeaderPath;
  const std::string expected = expected_text();
  EXPECT_TRUE(actual == expected) << fd::kDefaultFixedHeaderPath
                                  << " is stale; run: cmake --build <build-dir> --target regenerate-preview-gains"
                                  << "\nfirst difference at " << first_difference(actual, expected);
}

TEST(GeneratedFixedHeader, EveryGainAndFormatIsWhatTheFixedDriveConfigures) {
  fc::DriveConfig<float> cfg{};
  cfg.preview = fc::generated::kPreviewGainsDefault;
  fc::fixed::FixedDrive drive;
  drive.configure(cfg);
  ASSERT_TRUE(drive.counters().config.clean());
  const auto& h = fc::generated::kPreviewGainsFixedDefault;
  EXPECT_EQ(h.preview_steps, cfg.preview.preview_steps);
  EXPECT_EQ(static_cast<float>(h.slow_period_s), cfg.preview.slow_period_s);

  // every gain the drive reads: in the header, same raw, same format
  bool read_by_drive[3][fc::kMaxPreviewSteps][2][3] = {};
  std::size_t visited = 0;
  drive.pasmc().for_each_preview_gain([&](const char* matrix, std::size_t j, std::size_t r, std::size_t c,
                                          const auto& gain) {
    const fc::generated::FixedGain& g = header_gain(matrix, j, r, c);
    const std::string where = std::string(matrix) + "[" + std::to_string(j) + "][" + std::to_string(r) + "][" +
                              std::to_string(c) + "]";
    EXPECT_EQ(g.frac_bits, std::decay_t<decltype(gain)>::kFracBits) << where;
    EXPECT_EQ(g.raw, gain.raw()) << where;
    const int m = matrix[1] == 'e' ? 0 : matrix[1] == 'z' ? 1 : 2;
    EXPECT_FALSE(read_by_drive[m][j][r][c]) << where << " visited twice";
    read_by_drive[m][j][r][c] = true;
    ++visited;
  });
  EXPECT_EQ(visited, 4U + 6U + 2U * fc::kMaxPreviewSteps);

  // and the header has no gain the drive does not read (frac_bits -1 marks those)
  for (std::size_t r = 0; r < 2; ++r) {
    for (std::size_t c = 0; c < 2; ++c) EXPECT_EQ(h.Fe[r][c].frac_bits >= 0, read_by_drive[0][0][r][c]);
    for (std::size_t c = 0; c < 3; ++c) EXPECT_EQ(h.Fz[r][c].frac_bits >= 0, read_by_drive[1][0][r][c]);
    for (std::size_t j = 0; j < fc::kMaxPreviewSteps; ++j)
      for (std::size_t c = 0; c < 2; ++c)
        EXPECT_EQ(h.Fp[j][r][c].frac_bits >= 0, read_by_drive[2][j][r][c]) << "Fp[" << j << "][" << r << "][" << c;
  }
}

TEST(GeneratedFixedHeader, RecordsTheCommandTheEigenvaluesAndNoMachinePath) {
  const std::string text = expected_text();
  EXPECT_NE(text.find(std::string("// Command (from the repository root): ") + fd::kDefaultFixedHeaderCommand + "\n"),
            std::string::npos);
  EXPECT_NE(text.find("exact | with these Fe, Fz"), std::string::npos);
  EXPECT_NE(text.find("largest eigenvalue shift"), std::string::npos);
  EXPECT_EQ(text.find(FUELPUMP_SOURCE_DIR), std::string::npos);
}
