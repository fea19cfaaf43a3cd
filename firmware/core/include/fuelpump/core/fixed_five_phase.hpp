#pragma once
// Post-fault current control of the five phases left after one phase opens, in
// fixed point: the law of five_phase.hpp (FivePhaseXy<T>, minimum copper loss,
// isolated neutrals) with an integer-only step. See five_phase.hpp for the
// derivation; in short, with the open phase k along (c1, s1) in alpha-beta and
// (c5, s5) in x-y:
//   i_a    = c1 i_alpha + s1 i_beta            (alpha-beta current along phase k)
//   u_a    = c1 u_alpha + s1 u_beta
//   e_a    = p psi omega (s1 cos - c1 sin)(theta_apply)
//   D      = u_a - R i_a - e_a                 (L di_a/dt, V)
//   u_x'   = -R i_a - (Lz / L) D               (constrained x-y direction)
//   i_free = -s5 i_x + c5 i_y                  (free x-y direction, PI to zero)
//   u_free = clamp(-kp i_free + I, +-xy_max)   (I integrates -ki Tf i_free unless clamped)
//   u_x    = c5 u_x' - s5 u_free,  u_y = s5 u_x' + c5 u_free
//   budget = sqrt(u_x^2 + u_y^2)               (what the d-q loop leaves to x-y next step)
//
// Formats (docs/fixed_point.md, "Five-phase operation"): currents Amp = Q24, voltages
// Volt = Q20, the phase-axis coefficients and sin/cos Q30 (|.| <= 1), R Q26 (Ohm),
// p psi Q30 (Wb), Lz/L Q30, kp Q24 (V/A), ki Tf Q31 (V/A per step), xy_max Q20 (V),
// the d-q current limit squared after the fault Q18 (A^2). Each sum of products is
// formed exactly in int64 (add_held: a partial sum beyond the int64 range is held and
// counted) and rounded once to its format (round_shift_c: saturation counted). The
// caller passes the stage counter (FixedDrive: counters().xy).
//
// configure() converts the constants from float/double (configure time only);
// set_open_phase() takes its per-phase coefficients from integer tables and step()
// is integer only: no float, no libm.
#include <cstdint>

#include "fuelpump/core/drive.hpp"
#include "fuelpump/core/fixed/fixed.hpp"
#include "fuelpump/core/fixed/fixed_float.hpp"
#include "fuelpump/core/fixed/fixed_math.hpp"
#include "fuelpump/core/vsd.hpp"

namespace fuelpump::core::fixed {

class FixedFivePhaseXy {
 public:
  using Amp = Fixed<24>;
  using Amp2 = Fixed<18>;
  using Volt = Fixed<20>;
  using Speed = Fixed<20>;
  using Unit = Fixed<30>;

  // Phase axes of vsd.hpp, Q30 (the same integers as FixedDrive::kCos1 etc.).
  static constexpr std::int32_t kOne = 1 << 30;
  static constexpr std::int32_t kHalf = 1 << 29;
  static constexpr std::int32_t kR = 929887697;  // round(sqrt(3)/2 2^30)
  static constexpr std::int32_t kCos1[kPhases] = {kOne, -kHalf, -kHalf, kR, -kR, 0};
  static constexpr std::int32_t kSin1[kPhases] = {0, kR, -kR, kHalf, kHalf, -kOne};
  static constexpr std::int32_t kCos5[kPhases] = {kOne, -kHalf, -kHalf, -kR, kR, 0};
  static constexpr std::int32_t kSin5[kPhases] = {0, -kR, kR, kHalf, kHalf, -kOne};

  // Constants from the drive's configuration (float here only). Constants that do
  // not fit their format count in cfg.
  void configure(const DriveConfig<float>& c, SatCounter& cfg) {
    const MotorModel<float>& m = c.motor;
    r_ = from_double<26>(static_cast<double>(m.R_ohm), cfg);
    ppsi_ = from_double<30>(static_cast<double>(m.pole_pairs) * static_cast<double>(m.psi_Wb), cfg);
    lz_over_l_ = from_double<30>(static_cast<double>(m.Lz_H) / static_cast<double>(m.L_H), cfg);
    kp_ = from_double<24>(static_cast<double>(c.xy.kp_V_A), cfg);
    ki_tf_ = from_double<31>(static_cast<double>(c.xy.ki_V_As) * static_cast<double>(c.pwm_period_s), cfg);
    free_max_ = from_double<20>(static_cast<double>(c.limits.xy_voltage_max_V), cfg);
    // (current_max * 1/sqrt(3.25))^2: the float core's share, squared as the d-q room is
    const double share = static_cast<double>(kFivePhaseCurrentShare<float>);
    const double imax = static_cast<double>(c.limits.current_max_A) * share;
    imax2_ = from_double<18>(imax * imax, cfg);
    set_open_phase(0);
  }

  // Integer only: the axis coefficients of phase k (0..5) from the tables, the
  // free-direction integrator and the budget cleared. k outside 0..5 is the
  // caller's to reject (FixedDrive::set_open_phase).
  void set_open_phase(int k) {
    const int j = (k >= 0 && k < kPhases) ? k : 0;
    c1_ = Unit::from_raw(kCos1[j]);
    s1_ = Unit::from_raw(kSin1[j]);
    c5_ = Unit::from_raw(kCos5[j]);
    s5_ = Unit::from_raw(kSin5[j]);
    integral_ = Volt::zero();
    budget_ = Volt::zero();
  }

  Volt budget_V() const { return budget_; }
  // The d-q current limit squared after the fault (the peak phase current is sqrt(3.25) |i_dq|).
  Amp2 current_max2() const { return imax2_; }
  Volt integral_V() const { return integral_; }

  // The x-y voltages for the alpha-beta voltage about to be applied. omega: the
  // mechanical speed estimate; sca: sin/cos of the electrical angle over the period
  // the voltages act in. c: the stage counter.
  void voltages(Amp i_alpha, Amp i_beta, Amp i_x, Amp i_y, Volt u_alpha, Volt u_beta, Speed omega,
                const SinCosQ30& sca, Volt& ux, Volt& uy, SatCounter& c) {
    // |coefficient| <= 2^30, |raw| <= 2^31: each product <= 2^61, held sums.
    const auto p = [](std::int32_t k, std::int32_t v) { return detail::product(k, v); };
    const auto sum2 = [&c](std::int64_t a, std::int64_t b) { return detail::add_held(a, b, c); };
    const Amp i_a = Amp::from_raw(detail::round_shift_c<30>(sum2(p(c1_.raw(), i_alpha.raw()), p(s1_.raw(), i_beta.raw())), c));
    const Volt u_a = Volt::from_raw(detail::round_shift_c<30>(sum2(p(c1_.raw(), u_alpha.raw()), p(s1_.raw(), u_beta.raw())), c));
    const Unit rot = Unit::from_raw(detail::round_shift_c<30>(sum2(p(s1_.raw(), sca.c.raw()), -p(c1_.raw(), sca.s.raw())), c));
    const Volt wpsi = mul<20>(ppsi_, omega, c);
    const Volt e_a = mul<20>(wpsi, rot, c);
    // D = u_a - R i_a - e_a in Q50 (Volt Q20 2^30, R Q26 x Amp Q24)
    const std::int64_t r_ia = p(r_.raw(), i_a.raw());
    std::int64_t d50 = sum2(p(u_a.raw(), kOne), -r_ia);
    d50 = sum2(d50, -p(e_a.raw(), kOne));
    const Volt dv = Volt::from_raw(detail::round_shift_c<30>(d50, c));
    // u_x' = -R i_a - (Lz/L) D in Q50
    const Volt u_xc = Volt::from_raw(detail::round_shift_c<30>(sum2(-r_ia, -p(lz_over_l_.raw(), dv.raw())), c));
    // the free x-y current to zero (minimum copper loss)
    const Amp i_free = Amp::from_raw(detail::round_shift_c<30>(sum2(-p(s5_.raw(), i_x.raw()), p(c5_.raw(), i_y.raw())), c));
    Volt u_free = add(neg(mul<20>(kp_, i_free, c), c), integral_, c);
    const Volt bounded = clamp(u_free, neg(free_max_, c), free_max_);
    if (bounded == u_free) integral_ = sub(integral_, mul<20>(ki_tf_, i_free, c), c);
    u_free = bounded;
    ux = Volt::from_raw(detail::round_shift_c<30>(sum2(p(c5_.raw(), u_xc.raw()), -p(s5_.raw(), u_free.raw())), c));
    uy = Volt::from_raw(detail::round_shift_c<30>(sum2(p(s5_.raw(), u_xc.raw()), p(c5_.raw(), u_free.raw())), c));
    // budget = round(sqrt(ux^2 + uy^2)), from the exact sum (<= 2^63)
    const std::uint64_t mx = detail::magnitude(ux.raw());
    const std::uint64_t my = detail::magnitude(uy.raw());
    budget_ = Volt::from_raw(detail::from_sign_magnitude(false, detail::isqrt_round(mx * mx + my * my), c));
  }

 private:
  Unit c1_{}, s1_{}, c5_{}, s5_{};
  Fixed<26> r_{};
  Fixed<30> ppsi_{};
  Fixed<30> lz_over_l_{};
  Fixed<24> kp_{};
  Fixed<31> ki_tf_{};
  Volt free_max_{};
  Amp2 imax2_{};
  Volt integral_{};
  Volt budget_{};
};

}  // namespace fuelpump::core::fixed
