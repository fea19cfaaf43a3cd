#pragma once
// Fixed log-scale histogram of durations in nanoseconds, sized at compile time:
// no allocation, O(log bins) recording, exact counts, exact min/max/sum.
//
// Bins: [0, MinNs) underflow, then Decades * BinsPerDecade bins whose edges are
// MinNs * 10^(i / BinsPerDecade) rounded to the nanosecond, then [MaxNs, inf)
// overflow. The default Histogram covers 100 ns to 100 ms with 50 bins a decade.
//
// Percentiles (nearest rank: the ceil(q N)-th smallest sample) are reported as
// the upper edge of the bin that holds that sample, capped at the exact max:
// never below the true value, at most one bin width above it, i.e. by a factor
// of at most 10^(1/BinsPerDecade) (4.7 % at 50 a decade) plus the 1 ns rounding
// of the edges. Under MinNs a percentile reads MinNs (or the max if smaller);
// in the overflow bin it reads the exact max.
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>

namespace fuelpump::rt {

namespace detail {
constexpr double ipow(double x, int n) {
  double r = 1.0;
  for (int i = 0; i < n; ++i) r *= x;
  return r;
}
// n-th root of a > 1 by Newton's method from above (monotone convergence).
constexpr double nth_root(double a, int n) {
  double x = 1.0 + (a - 1.0) / n;  // >= the root (Bernoulli)
  for (int it = 0; it < 200; ++it) {
    const double next = x - (ipow(x, n) - a) / (n * ipow(x, n - 1));
    if (!(next < x)) break;
    x = next;
  }
  return x;
}
}  // namespace detail

template <std::int64_t MinNs, int Decades, int BinsPerDecade>
class LogHistogram {
  static_assert(MinNs > 0 && Decades > 0 && BinsPerDecade > 0, "empty histogram");

 public:
  static constexpr int kLogBins = Decades * BinsPerDecade;
  static constexpr std::size_t kBins = static_cast<std::size_t>(kLogBins) + 2U;  // + underflow, overflow
  static constexpr std::int64_t kMinNs = MinNs;
  static constexpr int kDecades = Decades;
  static constexpr int kBinsPerDecade = BinsPerDecade;
  // Upper bound of a percentile's error, as a ratio to the true value.
  static constexpr double kBinRatio = detail::nth_root(10.0, BinsPerDecade);

  static constexpr std::array<std::int64_t, static_cast<std::size_t>(kLogBins) + 1U> make_edges() {
    std::array<std::int64_t, static_cast<std::size_t>(kLogBins) + 1U> e{};
    for (int i = 0; i <= kLogBins; ++i) {
      const double v = static_cast<double>(MinNs) * detail::ipow(10.0, i / BinsPerDecade) *
                       detail::ipow(kBinRatio, i % BinsPerDecade);
      e[static_cast<std::size_t>(i)] = static_cast<std::int64_t>(v + 0.5);
    }
    return e;
  }
  static constexpr std::array<std::int64_t, static_cast<std::size_t>(kLogBins) + 1U> kEdges = make_edges();
  static constexpr std::int64_t kMaxNs = kEdges[static_cast<std::size_t>(kLogBins)];

  void reset() noexcept { *this = LogHistogram{}; }

  void record(std::int64_t v_ns) noexcept {
    const std::int64_t v = v_ns < 0 ? 0 : v_ns;
    ++counts_[bin_of(v)];
    ++total_;
    sum_ns_ += v;
    if (v > max_ns_) max_ns_ = v;
    if (v < min_ns_) min_ns_ = v;
  }

  static constexpr std::size_t bin_of(std::int64_t v) noexcept {
    if (v < kEdges[0]) return 0;
    if (v >= kMaxNs) return kBins - 1U;
    // first edge above v; bins 1..kLogBins are [kEdges[i-1], kEdges[i])
    std::size_t lo = 1;
    std::size_t hi = static_cast<std::size_t>(kLogBins);
    while (lo < hi) {
      const std::size_t mid = lo + (hi - lo) / 2U;
      if (v < kEdges[mid]) {
        hi = mid;
      } else {
        lo = mid + 1U;
      }
    }
    return lo;
  }
  static constexpr std::int64_t lower_edge_ns(std::size_t bin) noexcept { return bin == 0 ? 0 : kEdges[bin - 1U]; }
  static constexpr std::int64_t upper_edge_ns(std::size_t bin) noexcept {
    return bin + 1U >= kBins ? std::numeric_limits<std::int64_t>::max() : kEdges[bin];
  }

  std::uint64_t count(std::size_t bin) const noexcept { return counts_[bin]; }
  std::uint64_t total() const noexcept { return total_; }
  std::uint64_t underflow() const noexcept { return counts_[0]; }
  std::uint64_t overflow() const noexcept { return counts_[kBins - 1U]; }
  // Exact extremes and mean of the recorded samples (0 when empty).
  std::int64_t max_ns() const noexcept { return total_ == 0 ? 0 : max_ns_; }
  std::int64_t min_ns() const noexcept { return total_ == 0 ? 0 : min_ns_; }
  double mean_ns() const noexcept {
    return total_ == 0 ? 0.0 : static_cast<double>(sum_ns_) / static_cast<double>(total_);
  }

  // q in [0, 1]; resolved to parts per million (p99.9 = 0.999 exactly).
  std::int64_t percentile_ns(double q) const noexcept {
    const double ppm = q * 1e6 + 0.5;
    return percentile_ppm(ppm <= 0.0 ? 0U : (ppm >= 1e6 ? 1'000'000U : static_cast<std::uint32_t>(ppm)));
  }
  std::int64_t percentile_ppm(std::uint32_t ppm) const noexcept {
    if (total_ == 0) return 0;
    std::uint64_t rank = (static_cast<std::uint64_t>(ppm) * total_ + 999'999U) / 1'000'000U;
    if (rank == 0) rank = 1;
    std::uint64_t seen = 0;
    for (std::size_t b = 0; b < kBins; ++b) {
      seen += counts_[b];
      if (seen >= rank) {
        if (b == kBins - 1U) return max_ns_;
        const std::int64_t edge = upper_edge_ns(b);
        return edge < max_ns_ ? edge : max_ns_;
      }
    }
    return max_ns_;
  }

 private:
  std::array<std::uint64_t, kBins> counts_{};
  std::uint64_t total_ = 0;
  std::int64_t sum_ns_ = 0;
  std::int64_t max_ns_ = std::numeric_limits<std::int64_t>::min();
  std::int64_t min_ns_ = std::numeric_limits<std::int64_t>::max();
};

// 100 ns to 100 ms, 50 bins a decade (302 bins, 2.4 KiB of counts).
using Histogram = LogHistogram<100, 6, 50>;

}  // namespace fuelpump::rt
