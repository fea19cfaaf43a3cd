#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "fuelpump/rt/histogram.hpp"

namespace rt = fuelpump::rt;
using H = rt::Histogram;

namespace {
// Nearest-rank percentile of sorted samples: the ceil(q N)-th smallest.
std::int64_t true_percentile(const std::vector<std::int64_t>& sorted, std::uint32_t ppm) {
  const std::uint64_t n = sorted.size();
  std::uint64_t rank = (static_cast<std::uint64_t>(ppm) * n + 999'999U) / 1'000'000U;
  if (rank == 0) rank = 1;
  return sorted[rank - 1U];
}

void expect_within_resolution(const H& h, const std::vector<std::int64_t>& sorted) {
  for (const std::uint32_t ppm : {1U, 100'000U, 500'000U, 900'000U, 990'000U, 999'000U, 999'900U, 1'000'000U}) {
    const std::int64_t truth = true_percentile(sorted, ppm);
    const std::int64_t got = h.percentile_ppm(ppm);
    EXPECT_GE(got, truth) << "ppm " << ppm;
    // one bin at most, plus the 1 ns rounding of the edges
    EXPECT_LE(static_cast<double>(got), static_cast<double>(truth) * H::kBinRatio + 1.0) << "ppm " << ppm;
  }
}
}  // namespace

TEST(Histogram, EdgesAreLogSpacedFrom100nsTo100ms) {
  EXPECT_EQ(H::kBins, 302U);
  EXPECT_EQ(H::kEdges.front(), 100);
  EXPECT_EQ(H::kEdges[50], 1'000);
  EXPECT_EQ(H::kEdges[150], 100'000);
  EXPECT_EQ(H::kMaxNs, 100'000'000);
  EXPECT_NEAR(H::kBinRatio, std::pow(10.0, 1.0 / 50.0), 1e-12);
  for (std::size_t i = 1; i < H::kEdges.size(); ++i) EXPECT_GT(H::kEdges[i], H::kEdges[i - 1U]) << i;
}

TEST(Histogram, BinsHoldTheirEdges) {
  EXPECT_EQ(H::bin_of(0), 0U);
  EXPECT_EQ(H::bin_of(99), 0U);
  EXPECT_EQ(H::bin_of(100), 1U);
  EXPECT_EQ(H::bin_of(H::kMaxNs - 1), H::kBins - 2U);
  EXPECT_EQ(H::bin_of(H::kMaxNs), H::kBins - 1U);
  for (std::size_t b = 1; b + 1U < H::kBins; ++b) {
    EXPECT_EQ(H::bin_of(H::lower_edge_ns(b)), b);
    EXPECT_EQ(H::bin_of(H::upper_edge_ns(b) - 1), b);
  }
}

TEST(Histogram, CountsAddUpToTheSamples) {
  H h;
  std::uint64_t n = 0;
  for (std::int64_t v = -5; v < 300'000'000; v = v * 3 / 2 + 7) {
    h.record(v);
    ++n;
  }
  std::uint64_t sum = 0;
  for (std::size_t b = 0; b < H::kBins; ++b) sum += h.count(b);
  EXPECT_EQ(sum, n);
  EXPECT_EQ(h.total(), n);
  EXPECT_GT(h.underflow(), 0U);
  EXPECT_GT(h.overflow(), 0U);
}

TEST(Histogram, ExactExtremesAndMean) {
  H h;
  for (const std::int64_t v : {1'234, 56'789, 250'000'000, 3}) h.record(v);
  EXPECT_EQ(h.max_ns(), 250'000'000);
  EXPECT_EQ(h.min_ns(), 3);
  EXPECT_DOUBLE_EQ(h.mean_ns(), (1'234.0 + 56'789.0 + 250'000'000.0 + 3.0) / 4.0);
  EXPECT_EQ(h.percentile_ppm(1'000'000), 250'000'000);  // overflow bin reads the exact max
}

TEST(Histogram, NegativeDurationsCountAsZero) {
  H h;
  h.record(-10);
  EXPECT_EQ(h.underflow(), 1U);
  EXPECT_EQ(h.min_ns(), 0);
}

TEST(Histogram, PercentilesOfAUniformDistributionWithinOneBin) {
  H h;
  std::vector<std::int64_t> v;
  for (std::int64_t x = 1'000; x < 101'000; ++x) v.push_back(x);
  for (const std::int64_t x : v) h.record(x);
  expect_within_resolution(h, v);
}

TEST(Histogram, PercentilesOfALogUniformDistributionWithinOneBin) {
  H h;
  std::vector<std::int64_t> v;
  for (int i = 0; i < 60'000; ++i) v.push_back(static_cast<std::int64_t>(std::llround(150.0 * std::pow(10.0, i * 9e-5))));
  for (const std::int64_t x : v) h.record(x);
  std::sort(v.begin(), v.end());
  expect_within_resolution(h, v);
}

TEST(Histogram, PercentilesOfATailedDistributionWithinOneBin) {
  // 18 us body, a few long wake-ups: the shape a loop's latency has
  H h;
  std::vector<std::int64_t> v;
  for (int i = 0; i < 100'000; ++i) v.push_back(18'000 + (i % 97) * 50);
  for (int i = 0; i < 150; ++i) v.push_back(62'000 + i * 1'000);
  v.push_back(2'345'000);
  for (const std::int64_t x : v) h.record(x);
  std::sort(v.begin(), v.end());
  expect_within_resolution(h, v);
  EXPECT_EQ(h.max_ns(), 2'345'000);
}

TEST(Histogram, PercentilesAreMonotonic) {
  H h;
  for (int i = 0; i < 10'000; ++i) h.record(static_cast<std::int64_t>(100 + (i * 7919) % 1'000'000));
  std::int64_t prev = 0;
  for (std::uint32_t ppm = 0; ppm <= 1'000'000; ppm += 1'000) {
    const std::int64_t p = h.percentile_ppm(ppm);
    EXPECT_GE(p, prev) << ppm;
    prev = p;
  }
  EXPECT_EQ(prev, h.max_ns());
  EXPECT_EQ(h.percentile_ns(0.999), h.percentile_ppm(999'000));
}

TEST(Histogram, UnderMinimumReadsTheMinimumEdge) {
  H h;
  h.record(40);
  h.record(60);
  EXPECT_EQ(h.percentile_ppm(500'000), 60);  // capped at the exact max
  h.record(5'000);
  EXPECT_EQ(h.percentile_ppm(500'000), H::kMinNs);
}

TEST(Histogram, EmptyReadsZero) {
  const H h;
  EXPECT_EQ(h.percentile_ppm(500'000), 0);
  EXPECT_EQ(h.max_ns(), 0);
  EXPECT_EQ(h.total(), 0U);
}
