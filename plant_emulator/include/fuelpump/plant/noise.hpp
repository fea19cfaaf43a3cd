#pragma once
// Deterministic standard-normal source: std::mt19937_64 (its output sequence is
// fixed by the C++ standard) and our own Box-Muller transform, because the output
// of std::normal_distribution is implementation-defined.
#include <cmath>
#include <cstdint>
#include <random>

namespace fuelpump::plant {

class GaussianSource {
 public:
  explicit GaussianSource(std::uint64_t seed = 1) : engine_(seed) {}

  void reseed(std::uint64_t seed) {
    engine_.seed(seed);
    has_spare_ = false;
  }

  // One standard-normal draw (mean 0, standard deviation 1).
  double next() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = uniform_open();
    const double u2 = uniform_open();
    const double r = std::sqrt(-2.0 * std::log(u1));
    const double a = kTwoPiLocal * u2;
    spare_ = r * std::sin(a);
    has_spare_ = true;
    return r * std::cos(a);
  }

 private:
  static constexpr double kTwoPiLocal = 6.28318530717958647692;
  static constexpr int kMantissaShift = 11;                   // 64 - 53 bits
  static constexpr double kTwoPowMinus53 = 1.0 / 9007199254740992.0;

  // Uniform in the open interval (0, 1): 53 random bits, centred in their cell.
  double uniform_open() {
    const std::uint64_t bits = engine_() >> kMantissaShift;
    return (static_cast<double>(bits) + 0.5) * kTwoPowMinus53;
  }

  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace fuelpump::plant
