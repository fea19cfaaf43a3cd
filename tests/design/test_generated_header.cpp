// The checked-in firmware header is a pure function of the default design.
#include "fuelpump/design/report.hpp"
#include "fuelpump_preview_gains_default.hpp"  // checked in, via fuelpump_core

#include <gtest/gtest.h>

#include "text_compare.hpp"

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

namespace fd = fuelpump::design;

namespace {

using fuelpump::design::test::first_difference;
using fuelpump::design::test::read_file;

bool same_bits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

}  // namespace

TEST(GeneratedHeader, CheckedInHeaderIsNotStale) {
  const fd::DesignSpec spec;
  const std::string expected =
      fd::header_text(fd::design_preview_servo(spec), spec, fd::kDefaultHeaderCommand);
  const std::string actual = read_file(FUELPUMP_GENERATED_HEADER_PATH);
  ASSERT_FALSE(actual.empty()) << "cannot read " << fd::kDefaultHeaderPath;
  EXPECT_TRUE(actual == expected)
      << fd::kDefaultHeaderPath << " is stale; run: cmake --build <build-dir> --target "
      << "regenerate-preview-gains\nfirst difference at " << first_difference(actual, expected);
}

TEST(GeneratedHeader, CompiledValuesEqualTheDesignBitForBit) {
  const fd::DesignSpec spec;
  const auto want = fd::to_firmware_gains<float>(fd::design_preview_servo(spec), spec);
  const auto& got = fuelpump::core::generated::kPreviewGainsDefault;
  EXPECT_TRUE(same_bits(got.slow_period_s, want.slow_period_s));
  EXPECT_EQ(got.preview_steps, want.preview_steps);
  for (std::size_t i = 0; i < 2; ++i) {
    for (std::size_t c = 0; c < 2; ++c) EXPECT_TRUE(same_bits(got.Fe[i][c], want.Fe[i][c]));
    for (std::size_t c = 0; c < 3; ++c) EXPECT_TRUE(same_bits(got.Fz[i][c], want.Fz[i][c]));
    for (std::size_t j = 0; j < fuelpump::core::kMaxPreviewSteps; ++j) {
      for (std::size_t c = 0; c < 2; ++c) {
        EXPECT_TRUE(same_bits(got.Fp[j][i][c], want.Fp[j][i][c])) << "Fp[" << j << "]";
      }
    }
  }
}

TEST(GeneratedHeader, FloatLiteralsRoundTripExactly) {
  const float values[] = {0.0f,       -0.0f,        4.0f,       -6170444.5f,
                          1e-30f,     0.000500000024f, 3.14159274f, 16777217.0f,
                          std::numeric_limits<float>::max(), std::numeric_limits<float>::min(),
                          std::numeric_limits<float>::denorm_min()};
  for (const float v : values) {
    const std::string lit = fd::float_literal(v);
    ASSERT_EQ(lit.back(), 'f') << lit;
    ASSERT_NE(lit.find_first_of(".e"), std::string::npos) << lit;  // valid C++ float literal
    const std::string digits = lit.substr(0, lit.size() - 1);
    EXPECT_TRUE(same_bits(std::strtof(digits.c_str(), nullptr), v)) << lit;
  }
}

TEST(GeneratedHeader, RecordsTheCommandAndNoMachinePath) {
  const fd::DesignSpec spec;
  const std::string text =
      fd::header_text(fd::design_preview_servo(spec), spec, fd::kDefaultHeaderCommand);
  EXPECT_NE(text.find(std::string("// Command (from the repository root): ") +
                      fd::kDefaultHeaderCommand + "\n"),
            std::string::npos);
  EXPECT_EQ(text.find(FUELPUMP_SOURCE_DIR), std::string::npos);
}
