#pragma once
// The drive in fixed point: the control law of drive.hpp (PI | SMC | PASMC,
// PWM-delay compensation, x-y PI, field weakening, the preview servo, observer,
// reference shaping and pump map, inverse Park, SVPWM) whose step is integer
// only. Formats per signal: docs/fixed_point.md ("Formats as built").
//
// Public interface (stable; the PIL kernels and the float boundary use it):
//
//   using namespace fuelpump::core::fixed;
//   FixedDrive d;
//   d.configure(const DriveConfig<float>&);     // float/double here only: converts
//                                               // every constant to its Q format
//   d.reset_steady(Flow flow, const FixedSensorInputs&);   // integer only
//   d.step(const FixedSensorInputs&, const FixedDriveCommand&, FixedDriveOutput&);
//                                               // integer only, no libm, no float
//   d.telemetry()          -> const FixedDriveTelemetry&  (fixed values, the
//                             fields of DriveTelemetry<T>)
//   d.pasmc_telemetry()    -> FixedPasmcTelemetry
//   d.pasmc().for_each_preview_gain(f)   (the gains as configured, raw in their formats)
//   d.counters()           -> const FixedDriveCounters&   (one SatCounter per stage)
//   d.config()             -> const DriveConfig<float>&   (as configured)
//   d.preview_steps()
//
//   FixedSensorInputs { Amp i_phase_A[6]; Angle theta_m (2^32 per mechanical
//                       turn); Volt vdc_V; Flow flowmeter_m3_s; }
//   FixedDriveCommand { Flow flow_at_horizon_m3_s; bool enable; }
//   FixedDriveOutput  { Unit duty[6] (Q30, [0, 1]); bool enable; }
//   Amp = Fixed<24> (A), Volt = Fixed<20> (V), Speed = Fixed<20> (rad/s),
//   Accel = Fixed<15> (rad/s^2), Jerk = Fixed<1> (rad/s^3), ApS = Fixed<12> (A/s),
//   Flow = Fixed<40> (m^3/s), Unit = Fixed<30>, Torque = Fixed<24> (N m).
//
// Every arithmetic event of a step (a clipped result, a division by zero, a
// square root of a negative) is counted in the SatCounter of its stage; a nominal
// run keeps them all at zero (tests/sim). Constants that do not fit their format
// at configure() count in counters().config.
#include <cstddef>
#include <cstdint>

#include "fuelpump/core/drive.hpp"
#include "fuelpump/core/fixed/fixed.hpp"
#include "fuelpump/core/fixed/fixed_float.hpp"
#include "fuelpump/core/fixed/fixed_math.hpp"
#include "fuelpump/core/fixed_five_phase.hpp"

namespace fuelpump::core::fixed {

using Amp = Fixed<24>;     // A, +-128
using Amp2 = Fixed<18>;    // A^2, +-8192
using Volt = Fixed<20>;    // V, +-2048
using Speed = Fixed<20>;   // rad/s (mechanical), +-2048
using ESpeed = Fixed<18>;  // rad/s (electrical), +-8192
using Accel = Fixed<15>;   // rad/s^2, +-65536
using Jerk = Fixed<1>;     // rad/s^3, +-1.07e9
using ApS = Fixed<12>;     // A/s, +-5.2e5
using Flow = Fixed<40>;    // m^3/s, +-1.95e-3
using Unit = Fixed<30>;    // dimensionless, +-2 (sin, cos, duty, sat())
using Torque = Fixed<24>;  // N m, +-128
using Ohm = Fixed<26>;     // Ohm, +-32

// ---- small integer helpers of the step ----------------------------------------

// A 64-bit sum of products and values in Q(Fp), rounded once at the end. A
// partial sum beyond the int64 range is held at its end and counted.
template <int Fp>
class Acc {
 public:
  template <int Fa, int Fb>
  constexpr Acc& mac(Fixed<Fa> a, Fixed<Fb> b, SatCounter& c) {
    static_assert(Fa + Fb == Fp, "Acc<Fp>::mac: Fa + Fb must be Fp");
    put(detail::product(a.raw(), b.raw()), c);
    return *this;
  }
  template <int Fa, int Fb>
  constexpr Acc& msub(Fixed<Fa> a, Fixed<Fb> b, SatCounter& c) {
    static_assert(Fa + Fb == Fp, "Acc<Fp>::msub: Fa + Fb must be Fp");
    put(-detail::product(a.raw(), b.raw()), c);  // |product| <= 2^62: negation exact
    return *this;
  }
  // + x, exact (x 2^(Fp - F)) unless the sum leaves the 64-bit range (counted).
  template <int F>
  constexpr Acc& add(Fixed<F> x, SatCounter& c) {
    static_assert(Fp >= F && Fp - F <= 62, "Acc<Fp>::add: needs 0 <= Fp - F <= 62");
    constexpr int s = Fp - F;
    const std::int64_t r = x.raw();
    if constexpr (s > 31) {  // |x| 2^s can pass 2^63
      constexpr std::int64_t lim = INT64_MAX >> s;         // |x| <= lim: x 2^s fits int64
      constexpr std::int64_t lim2 = INT64_MAX >> (s - 1);  // |x| <= lim2: x 2^(s-1) fits int64
      if (r > lim || r < -lim) {
        if (r > lim2 || r < -lim2) {
          // |x 2^s| >= 2^64 > |acc| + 2^63 - 1: the exact sum is beyond the range on x's side
          detail::bump(c.saturated);
          acc_ = r > 0 ? INT64_MAX : INT64_MIN;
          return *this;
        }
        // 2^63 <= |x 2^s| < 2^64, yet acc + x 2^s may be in range (acc of the other sign):
        // add it as two exact halves of one sign. The partial sums move one way, so if the
        // first is held the exact sum is beyond that end too (held, counted once).
        const std::int64_t half = r * (std::int64_t{1} << (s - 1));
        std::int64_t first = 0;
        if (__builtin_add_overflow(acc_, half, &first)) {
          detail::bump(c.saturated);
          acc_ = r > 0 ? INT64_MAX : INT64_MIN;
          return *this;
        }
        acc_ = first;
        put(half, c);
        return *this;
      }
    }
    put(r * (std::int64_t{1} << s), c);  // s <= 31: |x| 2^s <= 2^62
    return *this;
  }
  template <int F>
  constexpr Acc& sub(Fixed<F> x, SatCounter& c) {
    return add(Fixed<F>::from_raw(x.raw() == INT32_MIN ? INT32_MAX : -x.raw()), c);
  }
  // - 4 a b as two held adds of -2 a b: a b of two int32 lies in [-2^62 + 2^31, 2^62],
  // so -2 a b in [-2^63, 2^63 - 2^32] fits int64; the sum is held and counted as any other.
  template <int Fa, int Fb>
  constexpr Acc& msub4(Fixed<Fa> a, Fixed<Fb> b, SatCounter& c) {
    static_assert(Fa + Fb + 2 == Fp, "Acc<Fp>::msub4: Fa + Fb + 2 must be Fp");
    const std::int64_t p2 = -2 * detail::product(a.raw(), b.raw());
    put(p2, c);
    put(p2, c);
    return *this;
  }
  template <int Fr>
  constexpr Fixed<Fr> result(SatCounter& c) const {
    return Fixed<Fr>::from_raw(detail::round_shift_c<Fp - Fr>(acc_, c));
  }
  constexpr std::int64_t raw() const { return acc_; }

 private:
  constexpr void put(std::int64_t p, SatCounter& c) { acc_ = detail::add_held(acc_, p, c); }
  std::int64_t acc_ = 0;
};

// The same sums as plain int64 adds (one SMLAL per product on the Cortex-M), rounded once
// by round_shift_product's form (no overflow test of the rounding add). Only where a range
// proof at the use shows |every partial sum| <= 2^63 - 2^(Fp - Fr) for every input: then it
// equals Acc<Fp> term by term and result by result (and counts only the result's own
// saturation, as Acc then does). Used by FixedPasmc's sliding-mode sums (issue 10, fifth round).
template <int Fp>
class PlainSum {
 public:
  template <int Fa, int Fb>
  constexpr PlainSum& mac(Fixed<Fa> a, Fixed<Fb> b, SatCounter&) {
    static_assert(Fa + Fb == Fp, "PlainSum<Fp>::mac: Fa + Fb must be Fp");
    acc_ += detail::product(a.raw(), b.raw());
    return *this;
  }
  template <int Fa, int Fb>
  constexpr PlainSum& msub(Fixed<Fa> a, Fixed<Fb> b, SatCounter&) {
    static_assert(Fa + Fb == Fp, "PlainSum<Fp>::msub: Fa + Fb must be Fp");
    acc_ -= detail::product(a.raw(), b.raw());
    return *this;
  }
  // + x 2^(Fp - F), exact for Fp - F <= 31 (|.| <= 2^62)
  template <int F>
  constexpr PlainSum& add(Fixed<F> x, SatCounter&) {
    static_assert(Fp >= F && Fp - F <= 31, "PlainSum<Fp>::add: needs 0 <= Fp - F <= 31");
    acc_ += std::int64_t{x.raw()} * (std::int64_t{1} << (Fp - F));
    return *this;
  }
  // - 4 a b: the caller's proof bounds it (|a b| <= 2^61 there)
  template <int Fa, int Fb>
  constexpr PlainSum& msub4(Fixed<Fa> a, Fixed<Fb> b, SatCounter&) {
    static_assert(Fa + Fb + 2 == Fp, "PlainSum<Fp>::msub4: Fa + Fb + 2 must be Fp");
    acc_ -= 4 * detail::product(a.raw(), b.raw());
    return *this;
  }
  template <int Fr>
  constexpr Fixed<Fr> result(SatCounter& c) const {
    return Fixed<Fr>::from_raw(detail::round_shift_product<Fp - Fr>(acc_, c));
  }
  constexpr std::int64_t raw() const { return acc_; }

 private:
  std::int64_t acc_ = 0;
};

namespace detail {
// x^2 <= 2^62 as one SMULL (the signed square is never negative).
constexpr std::uint64_t square_u64(std::int32_t x) { return static_cast<std::uint64_t>(product(x, x)); }
// round(sqrt(n)) of a uint64 (no tie possible), as a saturated int32.
constexpr std::int32_t sqrt_round_u64(std::uint64_t n, SatCounter& c) {
  return from_sign_magnitude(false, isqrt_round(n), c);
}
// The largest load L (the sum of a plain sum's term bounds in units of 2^31: |constant|
// raw for a constant times an int32, 1 for an int32 times an int32) for which
// 2^31 L <= 2^63 - 2^D: PlainSum<Fp> rounded by D = Fp - Fr then equals Acc<Fp> term by
// term and result by result (PlainSum's condition; the rounding add 2^(D-1) included).
template <int D>
constexpr std::uint64_t plain_sum_limit() {
  static_assert(D >= 1 && D <= 62, "plain_sum_limit: 1 <= D <= 62");
  return ((std::uint64_t{1} << 63) - (std::uint64_t{1} << D)) >> 31;
}
}  // namespace detail

// sqrt(a^2 + b^2) in the format of a and b, from the exact 64-bit sum, rounded once.
template <int F>
constexpr Fixed<F> hypot_of(Fixed<F> a, Fixed<F> b, SatCounter& c) {
  return Fixed<F>::from_raw(detail::sqrt_round_u64(detail::square_u64(a.raw()) + detail::square_u64(b.raw()), c));
}

// clamp(s * inv_layer, -1, 1) in Q30 from the exact product: the boundary layer's
// sat(), which clips by design (not counted).
template <int Fs, int Fi>
constexpr Unit sat_ratio(Fixed<Fs> s, Fixed<Fi> inv_layer) {
  static_assert(Fs + Fi <= 62 && Fs + Fi >= 30, "sat_ratio: product format out of reach");
  constexpr std::int64_t one = std::int64_t{1} << (Fs + Fi);
  std::int64_t p = detail::product(s.raw(), inv_layer.raw());
  p = p > one ? one : (p < -one ? -one : p);
  SatCounter none;  // |p| <= 1: cannot saturate
  return Unit::from_raw(detail::round_shift_c<Fs + Fi - 30>(p, none));
}

template <int F>
constexpr Unit sign_unit(Fixed<F> x) {
  return Unit::from_raw(x.raw() > 0 ? (1 << 30) : (x.raw() < 0 ? -(1 << 30) : 0));
}
template <int F>
constexpr int sign_int(Fixed<F> x) {
  return x.raw() > 0 ? 1 : (x.raw() < 0 ? -1 : 0);
}

// A configured constant k (Q Fk) whose products k e are rounded by D = 32 - S bits (mul<Fr>,
// Fk + Fe - Fr = D < 32), kept also as k 2^S (Q(Fk + S), the same value) where that fits
// int32, checked once at set() (issue 10, sixth round): the product then rounds by 32 bits,
// which needs no int32 range check (|floor(t 2^-32)| <= 2^31) and takes the high word. The
// same integer and the same count as mul<Fr>(k, e) for every e: the same real value k e 2^-D,
// rounded once by the same rule, and a result that fits int32 in both (|k 2^S e| <= 2^62).
// Where k 2^S does not fit, mul<Fr>(k, e) itself. Test FixedStages.FoldedGainsEqualTheirProducts.
template <int Fk, int S>
class FoldedGain {
  static_assert(S >= 1 && S <= 31 && Fk + S <= 62, "FoldedGain: 1 <= S <= 31, Fk + S <= 62");

 public:
  constexpr void set(Fixed<Fk> k) {
    k_ = k;
    const std::int64_t r = std::int64_t{k.raw()} * (std::int64_t{1} << S);
    folded_ = detail::fits_int32(r);
    k_fold_ = Fixed<Fk + S>::from_raw(folded_ ? static_cast<std::int32_t>(r) : 0);
  }
  template <int Fr, int Fe>
  constexpr Fixed<Fr> mul_by(Fixed<Fe> e, SatCounter& c) const {
    static_assert(Fk + S + Fe - Fr == 32, "FoldedGain::mul_by: the folded product must round by 32 bits");
    return folded_ ? mul<Fr>(k_fold_, e, c) : mul<Fr>(k_, e, c);
  }
  constexpr Fixed<Fk> value() const { return k_; }
  constexpr bool folded() const { return folded_; }
  constexpr void unfold() { folded_ = false; }  // test hook: mul<Fr>(k, e) itself

 private:
  Fixed<Fk> k_{};
  Fixed<Fk + S> k_fold_{};
  bool folded_ = false;
};

// The mean of n values summed as raw int64 (exact), rounded (ties away).
template <int F>
constexpr Fixed<F> mean_of(std::int64_t sum_raw, std::uint32_t n, SatCounter& c) {
  if (n == 0U) {
    detail::bump(c.div_by_zero);
    return Fixed<F>::zero();
  }
  const std::uint64_t q = detail::udiv_round(detail::magnitude(sum_raw), n);
  return Fixed<F>::from_raw(detail::from_sign_magnitude(sum_raw < 0, q, c));
}

// ---- signals ----------------------------------------------------------------------

struct FixedSensorInputs {
  Amp i_phase_A[kPhases];
  Angle theta_m;  // mechanical angle, 2^32 per turn
  Volt vdc_V;
  Flow flowmeter_m3_s;
};

struct FixedDriveCommand {
  Flow flow_at_horizon_m3_s;
  bool enable;
};

struct FixedDriveOutput {
  Unit duty[kPhases];  // [0, 1]
  bool enable;
};

struct FixedDriveTelemetry {
  Amp id_A, iq_A, ix_A, iy_A;
  Speed omega_rad_s;
  Accel accel_rad_s2;
  Torque load_torque_Nm;
  Amp id_ref_A;
  Speed omega_ref_rad_s;
  Flow shaped_flow_m3_s;
  Volt ud_V, uq_V, ux_V, uy_V;
  Volt u_demand_V, u_limit_V;
  bool voltage_limited;
  bool duty_clamped;
  bool slow_tick;
};

struct FixedPasmcTelemetry {
  Amp ym_id_A;
  Speed ym_omega_rad_s;
  Accel ym_accel_rad_s2;
  ApS v1;
  Jerk v2;
  Amp s1;
  Accel s2;
  ApS eps1;
  Jerk eps2;
  Fixed<34> gam1, gam2;
};

// One counter per stage of the step.
struct FixedDriveCounters {
  SatCounter config;        // constants that did not fit their format (configure)
  SatCounter measure;       // VSD, Park, known acceleration, voltage limit
  SatCounter observer;      // speed/load observer
  SatCounter delay;         // PWM-delay prediction, current room
  SatCounter current_loop;  // PI | SMC | PASMC fast step, voltage and current limits
  SatCounter xy;            // x-y PI
  SatCounter modulator;     // inverse Park, phases, SVPWM
  SatCounter reference;     // flow shaping, pump map, reference window
  SatCounter slow_loop;     // preview servo | speed PI, field weakening
  constexpr std::uint64_t total() const {
    return std::uint64_t{config.total()} + measure.total() + observer.total() + delay.total() +
           current_loop.total() + xy.total() + modulator.total() + reference.total() + slow_loop.total();
  }
};

struct FixedMech {
  Angle theta_m;
  Speed omega_rad_s;
  Accel accel_rad_s2;
  Torque load_torque_Nm;
};

struct FixedFastInputs {
  Amp id_A, iq_A;
  FixedMech mech;
  Volt u_limit_V;
  Amp iq_limit_A;
};

struct FixedVoltageCommand {
  Volt ud_V, uq_V, demand_V;
  bool limited;
};

// The nominal motor model's constants in their formats (configure time).
struct FixedMotor {
  Fixed<26> R;          // Ohm
  Fixed<26> p;          // pole pairs
  Fixed<38> pL;         // p L, H
  Fixed<30> ppsi;       // p psi, Wb
  Fixed<40> L;          // H (= 1 / G11)
  Fixed<20> G11;        // 1/L, A/(V s)
  Fixed<11> G22;        // Kt / (J L), rad/(V s^3)
  Fixed<50> inv_G22;
  Fixed<18> R_over_L;   // 1/s
  Fixed<20> kt_over_J;  // rad/(s^2 A)
  Fixed<24> B_over_J;   // 1/s
  Fixed<20> inv_J;      // 1/(kg m^2)
  Fixed<40> J;          // kg m^2
  Fixed<9> f2_iq;       // Lf^2 h2 coefficient of iq, rad/(s^3 A)
  Fixed<13> f2_w;       // of omega, 1/s^2
  Fixed<19> f2_wid;     // of omega id, 1/(s^2 A)
  Fixed<26> L_over_tf;  // V/A
  Fixed<35> tf_over_L;  // A/V
};

// ---- the pump map and the reference ---------------------------------------------

// Eq.(11)-(12) per unit: flow base 1e-3 m^3/s, pressure base 1e7 Pa.
class FixedFlowToSpeed {
 public:
  void configure(const PumpModel<float>& p, SatCounter& cfg) {
    const double rho = static_cast<double>(p.rho_kg_m3), cd = static_cast<double>(p.Cd),
                 at = static_cast<double>(p.At_m2), ao = static_cast<double>(p.Ao_m2);
    const double c1 = rho / (2.0 * cd * cd * ao * ao);
    const double k_leak = cd * at * core::sqrt_of(2.0 / rho);
    c1_pu_ = from_double<30>(c1 * kQb * kQb / kPb, cfg);
    c0_pu_ = from_double<30>((static_cast<double>(p.Pt_Pa) - static_cast<double>(p.Pi_Pa)) / kPb, cfg);
    k_leak_pu_ = from_double<31>(k_leak * core::sqrt_of(kPb) / kQb, cfg);
    qb_over_disp_ = from_double<21>(kQb / static_cast<double>(p.displacement_m3_rad), cfg);
  }
  Speed speed_rad_s(Flow q, SatCounter& c) const {
    const Fixed<30> q_pu = mul<30>(q, kInvQb, c);
    const Fixed<29> q2 = mul<29>(q_pu, q_pu, c);
    const Fixed<29> dp = add(rescale<29>(c0_pu_, c), mul<29>(c1_pu_, q2, c), c);
    const Fixed<29> dp_abs = abs(dp, c);
    const Fixed<30> root = sqrt_of<30>(dp_abs, c);
    Fixed<30> leak = mul<30>(k_leak_pu_, root, c);
    if (dp.raw() < 0) leak = neg(leak, c);
    // (Qb/disp) (q + leak): the sum passes 2 (Q30's range) near 108 L/min, so both
    // products go into one Q51 sum, rounded once
    Acc<51> w;
    w.mac(qb_over_disp_, q_pu, c).mac(qb_over_disp_, leak, c);
    return w.result<20>(c);
  }

 private:
  static constexpr double kQb = 1e-3;
  static constexpr double kPb = 1e7;
  static constexpr Fixed<20> kInvQb = Fixed<20>::from_raw(1000 << 20);
  Fixed<30> c1_pu_{}, c0_pu_{};
  Fixed<31> k_leak_pu_{};
  Fixed<21> qb_over_disp_{};
};

struct FixedReferenceWindow {
  std::size_t steps = 0;
  Speed omega_rad_s[kWindow]{};
  Flow flow_m3_s[kWindow]{};
  Flow shaped_now_m3_s{};
  Accel omega_dot_rad_s2{};
  Jerk omega_ddot_rad_s3{};
};

class FixedFlowReference {
 public:
  void configure(std::size_t preview_steps, std::size_t lead_steps, double filter_pole, double slow_period_s,
                 const FixedFlowToSpeed& map, std::size_t horizon_steps, SatCounter& cfg) {
    m_ = preview_steps < kMaxPreviewSteps ? preview_steps : kMaxPreviewSteps;
    h_ = horizon_steps < kMaxPreviewSteps ? horizon_steps : kMaxPreviewSteps;
    lead_ = lead_steps < kMaxLeadSteps ? lead_steps : kMaxLeadSteps;
    a_ = from_double<31>(filter_pole, cfg);
    // 1 - a exactly (the two sum to 2^31): a constant flow stays constant
    one_m_a_ = Fixed<31>::from_raw(a_.raw() > 0 ? static_cast<std::int32_t>((std::int64_t{1} << 31) - a_.raw()) : INT32_MAX);
    inv_ts_ = from_double<20>(1.0 / slow_period_s, cfg);
    inv_ts2_ = from_double<8>(1.0 / (slow_period_s * slow_period_s), cfg);
    map_ = map;
  }
  void reset(Flow q) {
    for (std::size_t j = 0; j < kWindow; ++j) raw_[j] = now_raw_[j] = q;
    shaped_ = shaped_now_ = q;
  }
  void push(Flow raw_at_horizon, SatCounter& c) {
    shaped_ = filter(shaped_, raw_[0], c);
    for (std::size_t j = 0; j < m_; ++j) raw_[j] = raw_[j + 1];
    raw_[m_] = raw_at_horizon;
    shaped_now_ = filter(shaped_now_, now_raw_[0], c);
    for (std::size_t j = 0; j < h_; ++j) now_raw_[j] = now_raw_[j + 1];
    now_raw_[h_] = raw_at_horizon;
  }
  void window(FixedReferenceWindow& w, SatCounter& c) const {
    w.steps = m_;
    w.shaped_now_m3_s = shaped_now_;
    Flow s = shaped_;
    Flow led[kWindow + kMaxLeadSteps + 2]{};
    const std::size_t n = m_ + lead_ + 2;
    for (std::size_t i = 0; i <= n; ++i) {
      led[i] = s;
      const Flow raw = i < m_ ? raw_[i] : raw_[m_];
      s = filter(s, raw, c);
    }
    for (std::size_t j = 0; j <= m_; ++j) {
      w.flow_m3_s[j] = led[j + lead_];
      w.omega_rad_s[j] = map_.speed_rad_s(w.flow_m3_s[j], c);
    }
    const Speed w0 = w.omega_rad_s[0];  // = map(led[lead_])
    const Speed w1 = map_.speed_rad_s(led[lead_ + 1], c);
    const Speed w2 = map_.speed_rad_s(led[lead_ + 2], c);
    w.omega_dot_rad_s2 = mul<15>(sub(w1, w0, c), inv_ts_, c);
    const Speed d2 = add(sub(w2, w1, c), sub(w0, w1, c), c);
    w.omega_ddot_rad_s3 = mul<1>(d2, inv_ts2_, c);
  }
  std::size_t preview_steps() const { return m_; }

 private:
  Flow filter(Flow s, Flow raw, SatCounter& c) const {
    Acc<71> a;
    a.mac(a_, s, c).mac(one_m_a_, raw, c);
    return a.result<40>(c);
  }
  Flow raw_[kWindow]{};
  Flow now_raw_[kWindow]{};
  Flow shaped_{}, shaped_now_{};
  Fixed<31> a_{}, one_m_a_{};
  Fixed<20> inv_ts_{};
  Fixed<8> inv_ts2_{};
  std::size_t m_ = 0, h_ = 0, lead_ = 0;
  FixedFlowToSpeed map_{};
};

// ---- observer -----------------------------------------------------------------------

class FixedSpeedObserver {
 public:
  void configure(double pole, double period_s, SatCounter& cfg) {
    constexpr double two_pi = 6.28318530717958647692;
    const double one_m_p = 1.0 - pole;
    const double a = 1.0 - pole * pole * pole;
    const double b = 1.5 * one_m_p * one_m_p * (1.0 + pole);
    const double g = 0.5 * one_m_p * one_m_p * one_m_p;
    l_theta_.set(from_double<31>(a, cfg));                                // per turn of error: turns
    l_omega_.set(from_double<19>(b / period_s * two_pi, cfg));            // rad/s per turn
    l_dist_ = from_double<11>(2.0 * g / (period_s * period_s) * two_pi, cfg);  // rad/s^2 per turn
    ts_ = from_double<45>(period_s, cfg);
    ts_turns_ = from_double<47>(period_s / two_pi, cfg);
    half_ts2_turns_ = from_double<52>(0.5 * period_s * period_s / two_pi, cfg);
    // The range proof of the advance's plain sum (Q67, rounded to Q32: shift 35): omega
    // and accel are int32 of any value (|x| <= 2^31), so every partial sum is within
    // 2^31 (|ts/2pi| + |ts^2/(4 pi)|) (raw values): plain when that is <= 2^63 - 2^35
    // (the rounding add 2^34 stays in range too). Checked once here, exactly in uint64;
    // otherwise the held form (Acc). Default 50 us: 2^30.06 of 2^32 - 16.
    plain_load_ = detail::magnitude(ts_turns_.raw()) + detail::magnitude(half_ts2_turns_.raw());
    plain_advance_ = plain_load_ <= detail::plain_sum_limit<35>();
  }
  void reset(Angle theta_m, Speed omega, Accel dist) {
    theta_ = theta_m;
    omega_ = omega;
    dist_ = dist;
  }
  FixedMech update(Angle theta_meas, Accel known_accel, const FixedMotor& m, SatCounter& c) {
    const Accel accel = add(known_accel, dist_, c);
    const Fixed<32> adv = plain_advance_ ? advance_with<PlainSum<67>>(accel, c) : advance_with<Acc<67>>(accel, c);
    const Angle theta_pred = angle_add(theta_, angle_from_turns(adv));
    const Speed omega_pred = add(omega_, mul<20>(ts_, accel, c), c);
    const Fixed<32> err = signed_turns(angle_sub(theta_meas, theta_pred));
    theta_ = angle_add(theta_pred, angle_from_turns(l_theta_.mul_by<32>(err, c)));
    omega_ = add(omega_pred, l_omega_.mul_by<20>(err, c), c);
    dist_ = add(dist_, mul<15>(l_dist_, err, c), c);
    return estimate(known_accel, m, c);
  }
  FixedMech estimate(Accel known_accel, const FixedMotor& m, SatCounter& c) const {
    return {theta_, omega_, add(known_accel, dist_, c), neg(mul<24>(m.J, dist_, c), c)};
  }
  Speed omega() const { return omega_; }
  // ts omega + ts^2/2 accel in turns (Q67 -> Q32, one rounding): Acc (held) or PlainSum
  // where configure()'s range proof holds (plain_advance)
  template <typename Sum>
  Fixed<32> advance_with(Accel accel, SatCounter& c) const {
    Sum adv;
    adv.mac(ts_turns_, omega_, c).mac(half_ts2_turns_, accel, c);
    return adv.template result<32>(c);
  }
  bool plain_advance() const { return plain_advance_; }
  std::uint64_t plain_load() const { return plain_load_; }  // the proof's left side (<= 2^32 - 16)
  void set_omega(Speed omega) { omega_ = omega; }             // test hook
  bool gains_folded() const { return l_theta_.folded() && l_omega_.folded(); }
  // test hook: the checked forms (held sum, unfolded gains)
  void force_checked_forms() {
    plain_advance_ = false;
    l_theta_.unfold();
    l_omega_.unfold();
  }

 private:
  Angle theta_{};
  Speed omega_{};
  Accel dist_{};
  FoldedGain<31, 1> l_theta_{};  // Q31; its products round by 31 bits (32 folded)
  FoldedGain<19, 1> l_omega_{};  // Q19; likewise
  Fixed<11> l_dist_{};
  Fixed<45> ts_{};
  Fixed<47> ts_turns_{};
  Fixed<52> half_ts2_turns_{};
  std::uint64_t plain_load_ = 0;
  bool plain_advance_ = false;  // configure(): the advance's range proof holds
};

// ---- shared pieces of the controllers ----------------------------------------------

// Circle limit with d-axis priority (limit_dq), exact on the raw integers.
inline bool limit_dq_fixed(Volt& ud, Volt& uq, Volt vmax, SatCounter& c) {
  bool limited = false;
  if (vmax.raw() < 0) vmax = Volt::zero();
  if (abs(ud, c) > vmax) {
    ud = ud.raw() < 0 ? neg(vmax, c) : vmax;
    limited = true;
  }
  const std::uint64_t v2 = detail::square_u64(vmax.raw());
  const std::uint64_t d2 = detail::square_u64(ud.raw());
  const std::uint64_t room = v2 > d2 ? v2 - d2 : 0U;
  // |uq| <= round(sqrt(room)) decided without the root: for u = |uq| >= 1 it holds
  // exactly when room >= u^2 - u + 1 (no tie: sqrt(room) = u - 1/2 is impossible)
  const auto u = static_cast<std::uint32_t>(detail::magnitude(uq.raw()));  // <= 2^31
  if (u == 0U || room >= std::uint64_t{u} * u - u + 1U) return limited;      // one UMULL: u^2 <= 2^62
  const Volt uq_max = Volt::from_raw(detail::sqrt_round_u64(room, c));
  uq = uq.raw() < 0 ? neg(uq_max, c) : uq_max;
  return true;
}

// with_demand = false: the caller sets demand_V itself (SMC, PASMC: |u| before the current bound).
inline FixedVoltageCommand limited_command_fixed(Volt ud, Volt uq, Volt vmax, SatCounter& c, bool with_demand = true) {
  FixedVoltageCommand cmd{ud, uq, with_demand ? hypot_of(ud, uq, c) : Volt::zero(), false};
  cmd.limited = limit_dq_fixed(cmd.ud_V, cmd.uq_V, vmax, c);
  return cmd;
}

// R iq + we (L id + psi), Q50 (bound_uq_for_current's back-EMF), as an accumulator.
inline Acc<50> back_emf_q(const FixedMotor& m, Ohm weL, Amp id, Amp iq, Speed omega, SatCounter& c) {
  Acc<50> a;
  a.mac(m.R, iq, c).mac(weL, id, c).mac(m.ppsi, omega, c);
  return a;
}

// uq_window_for_current: the q voltages for which the one-step prediction of iq
// stays within +-iq_limit, exact in Q50 (the window can reach beyond Volt's range).
struct FixedUqWindow {
  std::int64_t lo_q50, hi_q50;
};

inline std::int64_t volt_q50(Volt v) { return std::int64_t{v.raw()} * (std::int64_t{1} << 30); }  // |v| < 2^61

// UqModelError (controller_io.hpp) in integers: the same residual, low-pass, bound
// and window. Sums in Q50 (volts, exact): the center (back EMF - L/tf iq) held within
// +-2^61 (counted), so with |uq| < 2^61, |L/tf iq_limit| <= 2^62 and |2 e| <= 2^58 the
// prediction and the window stay in int64 for any input; the residual, the one
// difference that could pass 2^63 (opposite extremes two steps running), is held and
// counted. The estimate is a Volt (Q20): the low-pass as round((r - e) / 4) from the
// residual in Q50, bounded to +-100 V before it, one rounding.
class FixedUqModelError {
 public:
  static constexpr int kGainShift = 2;  // UqModelError::kGain = 2^-2
  void reset() {
    primed_ = false;
    error_ = Volt::zero();
  }
  // plain_emf: the back EMF's three products as plain int64 adds, for a caller whose range
  // proof covers them (FixedPasmc::bind_motor: |R| + |p psi| + |L/tf| <= 2^31 - 1, so
  // |R iq| + |weL id| + |p psi w| + |L/tf iq| <= 2^62 + 2^31 (2^31 - 1) < 2^63 for any
  // int32 iq, id, w and weL); else each partial sum held and counted (Acc).
  FixedUqWindow window(const FixedMotor& m, const FixedFastInputs& in, Ohm weL, SatCounter& c, bool plain_emf = false) {
    // L/tf iq and (below) L/tf iq_limit: one product each, exact (|.| <= 2^62), no sum to hold
    const std::int64_t k_iq = detail::product(m.L_over_tf.raw(), in.iq_A.raw());
    std::int64_t center = 0;
    if (plain_emf) {
      PlainSum<50> e;
      e.mac(m.R, in.iq_A, c).mac(weL, in.id_A, c).mac(m.ppsi, in.mech.omega_rad_s, c);
      center = e.raw() - k_iq;  // within 2^62 + 2^31 (2^31 - 1): the caller's proof
    } else {
      // held: the back EMF and the difference can each pass int64 at the inputs' extremes
      center = detail::add_held(back_emf_q(m, weL, in.id_A, in.iq_A, in.mech.omega_rad_s, c).raw(), -k_iq, c);
    }
    // The center held within +-2^61 (+-2048 V, Volt's own range), counted: every sum below
    // then stays in int64 for any input (|half| <= 2^62, |shift| <= 2^58, |uq| < 2^61 in
    // Q50), which the forms before issue 10's fifth round did not ensure (a back EMF
    // beyond 2^62 at the int32 extremes of weL and id overflowed center - half or
    // uq - center: undefined behaviour, found by FixedStages.PasmcPlainSumsEqualTheHeldSums
    // under UBSan). A center beyond Volt's range means a back EMF no bus can meet: the
    // window then lies beyond every uq either way.
    constexpr std::int64_t kCenterMax = std::int64_t{1} << 61;
    if (center > kCenterMax || center < -kCenterMax) {
      detail::bump(c.saturated);
      center = center > 0 ? kCenterMax : -kCenterMax;
    }
    center_q50_ = center;
    if (primed_) {
      constexpr std::int64_t kMax = std::int64_t{100} << 50;  // UqModelError::kErrorMax_V
      std::int64_t r = detail::add_held(k_iq, -predicted_q50_, c);
      r = r > kMax ? kMax : (r < -kMax ? -kMax : r);
      // e += round((r - e) / 4) with r in Q50 and e in Q20, one rounding (issue 10, fifth
      // round; before: r rounded to Q20 first, then the gap / 4): |r| <= 100 V, |e| <= 100 V
      // (each step moves e a quarter of the way to a value within +-100 V), so
      // |r - e 2^30| <= 2^57.7: the rounding add (2^31) cannot overflow
      const std::int64_t gap = r - std::int64_t{error_.raw()} * (std::int64_t{1} << 30);  // Q50
      error_ = Volt::from_raw(error_.raw() + detail::round_shift_product<30 + kGainShift>(gap, c));
    }
    const std::int64_t half = detail::product(m.L_over_tf.raw(), in.iq_limit_A.raw());
    const std::int64_t shift = std::int64_t{error_.raw()} * (std::int64_t{1} << 31);  // 2 e, Q50
    const std::int64_t n_lo = center_q50_ - half, n_hi = center_q50_ + half;
    const std::int64_t s_lo = n_lo - shift, s_hi = n_hi - shift;
    const std::int64_t lo = s_lo > n_lo ? s_lo : n_lo, hi = s_hi < n_hi ? s_hi : n_hi;
    return lo <= hi ? FixedUqWindow{lo, hi} : FixedUqWindow{s_lo, s_hi};
  }
  void applied(Volt uq) {
    predicted_q50_ = volt_q50(uq) - center_q50_;
    primed_ = true;
  }
  Volt error_V() const { return error_; }

 private:
  std::int64_t center_q50_ = 0;
  std::int64_t predicted_q50_ = 0;
  Volt error_{};
  bool primed_ = false;
};

// bound_uq_for_current: uq within the window. True when it acted.
inline bool bound_uq_fixed(const FixedUqWindow& w, Volt& uq, SatCounter& c) {
  const std::int64_t u = volt_q50(uq);
  if (u > w.hi_q50) {
    uq = Volt::from_raw(detail::round_shift_c<30>(w.hi_q50, c));
    return true;
  }
  if (u < w.lo_q50) {
    uq = Volt::from_raw(detail::round_shift_c<30>(w.lo_q50, c));
    return true;
  }
  return false;
}

// current_safe_command (controller_io.hpp): d-axis priority while the uq it leaves is
// inside the current window, else q gets what the bound needs (within the circle), d the rest.
inline FixedVoltageCommand current_safe_command_fixed(Volt ud, Volt uq, const FixedUqWindow& w, Volt vmax,
                                                      SatCounter& c) {
  FixedVoltageCommand cmd = limited_command_fixed(ud, uq, vmax, c, false);
  const std::int64_t u = volt_q50(cmd.uq_V);
  if (cmd.limited && (u < w.lo_q50 || u > w.hi_q50)) {
    if (vmax.raw() < 0) vmax = Volt::zero();
    const std::int64_t bound = u < w.lo_q50 ? w.lo_q50 : w.hi_q50;
    const std::int64_t vq = volt_q50(vmax);
    // the bound within [-vmax, vmax], then rounded to Volt (it fits: |vmax| < 2048 V)
    Volt need = vmax;
    if (bound < -vq) {
      need = neg(vmax, c);
    } else if (bound <= vq) {
      need = Volt::from_raw(detail::round_shift_c<50 - 20>(bound, c));
    }
    const std::uint64_t v2 = detail::square_u64(vmax.raw());
    const std::uint64_t q2 = detail::square_u64(need.raw());
    const Volt ud_max = Volt::from_raw(detail::sqrt_round_u64(v2 > q2 ? v2 - q2 : 0U, c));
    cmd.uq_V = need;
    cmd.ud_V = clamp(ud, neg(ud_max, c), ud_max);
  }
  return cmd;
}

// Lf h1 and Lf^2 h2 of Eq.(14) (the G terms are constants of FixedMotor).
struct FixedFl {
  ApS F1;
  Jerk F2;
};
inline FixedFl fl_terms_fixed(const FixedMotor& m, Amp id, Amp iq, Speed omega, SatCounter& c) {
  const ESpeed we = mul<18>(m.p, omega, c);
  Acc<42> f1;
  f1.msub(m.R_over_L, id, c).mac(we, iq, c);
  const Fixed<14> wid = mul<14>(omega, id, c);
  Acc<33> f2;
  f2.msub(m.f2_iq, iq, c).mac(m.f2_w, omega, c).msub(m.f2_wid, wid, c);
  return {f1.result<12>(c), f2.result<1>(c)};
}

// The motor model's constants in their formats, with the fast period tf (configure time).
inline FixedMotor make_fixed_motor(const MotorModel<float>& mf, double tf, SatCounter& k) {
  const auto d = [](float x) { return static_cast<double>(x); };
  const double R = d(mf.R_ohm), L = d(mf.L_H), psi = d(mf.psi_Wb), J = d(mf.J_kgm2), B = d(mf.B_Nms),
               p = d(mf.pole_pairs);
  const double kt = 3.0 * p * psi;
  const double kt_j = kt / J, b_j = B / J, r_l = R / L;
  FixedMotor m{};
  m.R = from_double<26>(R, k);
  m.p = from_double<26>(p, k);
  m.pL = from_double<38>(p * L, k);
  m.ppsi = from_double<30>(p * psi, k);
  m.L = from_double<40>(L, k);
  m.G11 = from_double<20>(1.0 / L, k);
  m.G22 = from_double<11>(kt_j / L, k);
  m.inv_G22 = from_double<50>(L / kt_j, k);
  m.R_over_L = from_double<18>(r_l, k);
  m.kt_over_J = from_double<20>(kt_j, k);
  m.B_over_J = from_double<24>(b_j, k);
  m.inv_J = from_double<20>(1.0 / J, k);
  m.J = from_double<40>(J, k);
  m.f2_iq = from_double<9>(kt_j * r_l + kt_j * b_j, k);
  m.f2_w = from_double<13>(b_j * b_j - kt_j * p * psi / L, k);
  m.f2_wid = from_double<19>(kt_j * p, k);
  m.L_over_tf = from_double<26>(L / tf, k);
  m.tf_over_L = from_double<35>(tf / L, k);
  return m;
}

// ---- PASMC --------------------------------------------------------------------------

class FixedPasmc {
 public:
  void configure(const PreviewGains<float>& pg, const PasmcGains<float>& g, double tf, std::uint32_t n,
                 SatCounter& cfg) {
    const auto d = [](float x) { return static_cast<double>(x); };
    m_steps_ = pg.preview_steps < kMaxPreviewSteps ? pg.preview_steps : kMaxPreviewSteps;
    fe00_ = from_double<19>(d(pg.Fe[0][0]), cfg);
    fe01_ = from_double<23>(d(pg.Fe[0][1]), cfg);
    fz00_ = from_double<19>(d(pg.Fz[0][0]), cfg);
    fz01_ = from_double<23>(d(pg.Fz[0][1]), cfg);
    fz02_ = from_double<28>(d(pg.Fz[0][2]), cfg);
    fe10_ = from_double<5>(d(pg.Fe[1][0]), cfg);
    fe11_ = from_double<9>(d(pg.Fe[1][1]), cfg);
    fz10_ = from_double<5>(d(pg.Fz[1][0]), cfg);
    fz11_ = from_double<9>(d(pg.Fz[1][1]), cfg);
    fz12_ = from_double<14>(d(pg.Fz[1][2]), cfg);
    for (std::size_t j = 0; j < kMaxPreviewSteps; ++j) {
      fp01_[j] = from_double<23>(d(pg.Fp[j][0][1]), cfg);
      fp11_[j] = from_double<9>(d(pg.Fp[j][1][1]), cfg);
    }
    alpha1_ = from_double<19>(d(g.alpha1), cfg);
    alpha2_ = from_double<21>(d(g.alpha2), cfg);
    lambda2_ = from_double<13>(d(g.lambda2), cfg);
    alpha1_q18_ = from_double<18>(d(g.alpha1), cfg);
    alpha2_q18_ = from_double<18>(d(g.alpha2), cfg);
    k1_ = from_double<18>(d(g.k1), cfg);
    k2_ = from_double<18>(d(g.k2), cfg);
    layer1_ = from_double<24>(d(g.layer1_A), cfg);
    layer2_ = from_double<15>(d(g.layer2_rad_s2), cfg);
    inv_layer1_ = from_double<28>(1.0 / d(g.layer1_A), cfg);
    inv_layer2_ = from_double<38>(1.0 / d(g.layer2_rad_s2), cfg);
    tf_keps1_ = from_double<45>(tf * d(g.k_eps1), cfg);
    tf_keps2_ = from_double<41>(tf * d(g.k_eps2), cfg);
    k_gam1_ = from_double<49>(d(g.k_gam1), cfg);
    k_gam2_ = from_double<59>(d(g.k_gam2), cfg);
    eps1_max_ = from_double<12>(d(g.eps1_max), cfg);
    eps2_max_ = from_double<1>(d(g.eps2_max), cfg);
    gam1_max_ = from_double<34>(d(g.gam1_max), cfg);
    gam2_max_ = from_double<34>(d(g.gam2_max), cfg);
    em2_max_ = from_double<20>(d(g.em2_max_rad_s), cfg);
    tf_ = from_double<45>(tf, cfg);
    half_tf2_ = from_double<59>(0.5 * tf * tf, cfg);
    inv_tf_ = from_double<16>(1.0 / tf, cfg);
    n_ = n;
  }

  void reset(Amp id, Speed omega, Accel accel) {
    ym1_ = id;
    ym2_ = omega;
    ym3_ = accel;
    z1_prev_ = ym1_;
    z2_prev_ = ym2_;
    z3_prev_ = ym3_;
    v1_ = ApS::zero();
    v2_ = Jerk::zero();
    v1_sum_ = v2_sum_ = 0;
    int1_ = Fixed<34>::zero();
    int2_ = Fixed<28>::zero();
    uq_error_.reset();
    eps1_ = ApS::zero();
    eps2_ = Jerk::zero();
    gam1_ = gam2_ = Fixed<34>::zero();
    s1_ = Amp::zero();
    s2_ = Accel::zero();
  }

  void slow_step(const FixedReferenceWindow& w, Amp id_ref, SatCounter& c) {
    const Amp e0 = sub(ym1_, id_ref, c);
    const Speed e1 = sub(ym2_, w.omega_rad_s[0], c);
    const Amp dz0 = sub(ym1_, z1_prev_, c);
    const Speed dz1 = sub(ym2_, z2_prev_, c);
    const Accel dz2 = sub(ym3_, z3_prev_, c);
    z1_prev_ = ym1_;
    z2_prev_ = ym2_;
    z3_prev_ = ym3_;
    Acc<43> r0;
    r0.mac(fe00_, e0, c).mac(fe01_, e1, c).mac(fz00_, dz0, c).mac(fz01_, dz1, c).mac(fz02_, dz2, c);
    Acc<29> r1;
    r1.mac(fe10_, e0, c).mac(fe11_, e1, c).mac(fz10_, dz0, c).mac(fz11_, dz1, c).mac(fz12_, dz2, c);
    for (std::size_t j = 1; j <= m_steps_; ++j) {
      const Speed dyd = sub(w.omega_rad_s[j], w.omega_rad_s[j - 1], c);
      r0.mac(fp01_[j - 1], dyd, c);
      r1.mac(fp11_[j - 1], dyd, c);
    }
    v1_ = add(mean_of<12>(v1_sum_, n_, c), r0.result<12>(c), c);
    v2_ = add(mean_of<1>(v2_sum_, n_, c), r1.result<1>(c), c);
    v1_sum_ = v2_sum_ = 0;
  }

  FixedVoltageCommand fast_step(const FixedMotor& m, const FixedFastInputs& in, Ohm weL, SatCounter& c) {
    // current limit on the model's acceleration
    const AccelBounds bounds = plain_sums_ ? accel_bounds_with<PlainSum<44>>(bound_motor_, in.iq_limit_A, ym2_,
                                                                             in.mech.load_torque_Nm, c)
                                           : accel_bounds(m, in.iq_limit_A, ym2_, in.mech.load_torque_Nm, c);
    const Fixed<14> a_hi = bounds.hi;
    const Fixed<14> a_lo = bounds.lo;
    ApS v1 = v1_;
    Jerk v2 = accel_bounded_rate(v2_, a_lo, a_hi, c);

    const Amp em1 = sub(in.id_A, ym1_, c);
    const Speed em2 = sub(in.mech.omega_rad_s, ym2_, c);
    const Accel dem2 = sub(in.mech.accel_rad_s2, ym3_, c);
    s1_ = add(em1, mul<24>(alpha1_, int1_, c), c);
    // s2 in Q41: plain when bind_motor's proof holds (plain_sums_), else held
    s2_ = plain_sums_ ? surface2<PlainSum<41>>(dem2, em2, c) : surface2<Acc<41>>(dem2, em2, c);

    const SlidingIn x{in.id_A, in.iq_A, in.mech.omega_rad_s, em1, em2, dem2, v1, v2};
    // the plain sums with the constants they were proven for (bind_motor's copy: FixedDrive
    // binds the m it passes here), else the held sums with m's
    const SlidingLaw law = plain_sums_ ? sliding_law<PlainSum<42>, PlainSum<33>>(bound_motor_, x, c)
                                       : sliding_law<Acc<42>, Acc<33>>(m, x, c);
    const ApS phi1 = law.q_phi1;  // -phi1, -phi2: only their magnitudes are used below
    const Jerk phi2 = law.q_phi2;
    const Volt u1 = mul<20>(law.q_n1, m.L, c);  // Eq.(27): u1 = -n1 / G11 = (-n1) L
    const Volt u2 = mul<20>(law.q_n2, m.inv_G22, c);

    Volt uq_bounded = u2;
    const FixedUqWindow uq_window = plain_sums_ ? uq_error_.window(bound_motor_, in, weL, c, true)
                                                : uq_error_.window(m, in, weL, c);
    const bool current_limited = bound_uq_fixed(uq_window, uq_bounded, c);
    FixedVoltageCommand cmd = current_safe_command_fixed(u1, uq_bounded, uq_window, in.u_limit_V, c);
    uq_error_.applied(cmd.uq_V);
    cmd.demand_V = hypot_of(u1, u2, c);
    const bool limited = cmd.limited || current_limited;
    // the limiters' corrections of v; none when the command is the law's own (the common
    // case: a zero difference adds exactly nothing, so skipping it is the same integers)
    if (cmd.ud_V != u1) v1 = add(v1, mul<12>(m.G11, sub(cmd.ud_V, u1, c), c), c);
    if (cmd.uq_V != u2) v2 = add(v2, mul<1>(m.G22, sub(cmd.uq_V, u2, c), c), c);

    if (!limited) {
      int1_ = add(int1_, mul<34>(tf_, em1, c), c);
      int2_ = add(int2_, mul<28>(tf_, em2, c), c);
      adapt1(phi1, c);
      adapt2(phi2, c);
    }

    ym1_ = add(ym1_, mul<24>(tf_, v1, c), c);
    ym2_ = add(ym2_, plain_sums_ ? model_speed_step<PlainSum<60>>(v2, c) : model_speed_step<Acc<60>>(v2, c), c);
    ym3_ = add(ym3_, mul<15>(tf_, v2, c), c);
    if (current_limited && sign_int(sub(ym3_, in.mech.accel_rad_s2, c)) == sign_int(sub(uq_bounded, u2, c))) {
      ym3_ = in.mech.accel_rad_s2;
    }
    const Speed gap = sub(ym2_, in.mech.omega_rad_s, c);
    if (abs(gap, c) > em2_max_) {
      ym2_ = gap.raw() > 0 ? add(in.mech.omega_rad_s, em2_max_, c) : sub(in.mech.omega_rad_s, em2_max_, c);
      if (sign_int(sub(ym3_, in.mech.accel_rad_s2, c)) == sign_int(gap)) ym3_ = in.mech.accel_rad_s2;
    }
    v1_sum_ += v1.raw();
    v2_sum_ += v2.raw();
    last_v1_ = v1;
    last_v2_ = v2;
    return cmd;
  }

  // The sliding-mode law's two sums (issue 10, fifth round), negated (q = -phi, -n: |phi|
  // is what k_sw and the adaptation use, and u = -n / G = q_n / G needs no negation):
  //   S1 = R/L id - we iq - alpha1 em1                          Q42 (F1 = -R/L id + we iq)
  //   -phi1 = round(S1) + v1,   -n1 = round(S1 - k1 s1 - k_sw1 sat(s1 / layer1)) + v1   Q12
  //   S2 = f2_iq iq - f2_w w + f2_wid (w id) - alpha2 dem2 - lambda2 em2   Q33 (F2 likewise)
  //   -phi2 = round(S2) + v2,   -n2 = round(S2 - k2 s2 - 4 k_sw2 sat(s2 / layer2)) + v2  Q1
  // n continues phi's exact sum; v (an integer of the result format) is added after the
  // rounding, saturated (as v + round(S), equal to round(S + v) but at exact ties whose sign
  // v flips). Four roundings and two saturating adds where the per-operation form had 14
  // roundings and 12 saturating adds/subtractions.
  struct SlidingIn {
    Amp id, iq;
    Speed omega;
    Amp em1;
    Speed em2;
    Accel dem2;
    ApS v1;
    Jerk v2;
  };
  struct SlidingLaw {
    ApS q_phi1, q_n1;
    Jerk q_phi2, q_n2;
  };
  template <typename Sum1, typename Sum2>
  __attribute__((always_inline)) SlidingLaw sliding_law(const FixedMotor& m, const SlidingIn& x, SatCounter& c) const {
    const ESpeed we = mul<18>(m.p, x.omega, c);
    Sum1 a1;
    a1.mac(m.R_over_L, x.id, c).msub(we, x.iq, c).msub(alpha1_q18_, x.em1, c);
    const ApS q_phi1 = add(a1.template result<12>(c), x.v1, c);
    const Fixed<14> wid = mul<14>(x.omega, x.id, c);
    Sum2 a2;
    a2.mac(m.f2_iq, x.iq, c).msub(m.f2_w, x.omega, c).mac(m.f2_wid, wid, c);
    a2.msub(alpha2_q18_, x.dem2, c).msub(lambda2_, x.em2, c);
    const Jerk q_phi2 = add(a2.template result<1>(c), x.v2, c);
    const ApS k_sw1 = add(eps1_, mul<12>(gam1_, abs(q_phi1, c), c), c);
    const Jerk k_sw2 = add(eps2_, mul<1>(gam2_, abs(q_phi2, c), c), c);
    a1.msub(k1_, s1_, c).msub(k_sw1, sat_ratio(s1_, inv_layer1_), c);
    a2.msub(k2_, s2_, c).msub4(k_sw2, sat_ratio(s2_, inv_layer2_), c);
    return {q_phi1, add(a1.template result<12>(c), x.v1, c), q_phi2, add(a2.template result<1>(c), x.v2, c)};
  }

  // The range proof of the plain sums (PlainSum: no overflow test per add), checked once
  // for the motor's and the gains' constants; fast_step takes the plain form only when it
  // holds, else the held form (Acc), exact or counted for any constants. Every other
  // factor is an int32 of any value (|x| <= 2^31), except:
  //   |sat()| <= 2^30 (Q30, clamped to +-1);
  //   |k_sw| <= K = min(2^31, |eps_max| + floor(|gam_max| / 8) + 1): eps and gam stay
  //   within [0, max] (or at max when max < 0: adapt's clamp), mul<12|1>(gam (Q34), |q|
  //   (Q12|Q1), |q| < 2^31) is round(gam |q| 2^-34) <= floor(|gam_max| / 8) + 1, and the
  //   saturating add keeps the bound.
  // Every partial sum is within the sum of the bounds of all the terms (raw values R):
  //   Q42: 2^31 (|R/L| + |alpha1| + |k1|) + 2^62 (we iq) + 2^30 K1 <= 2^63 - 1 - 2^29
  //        <=> 2 (|R/L| + |alpha1| + |k1|) + K1 <= 2^32 - 1
  //   Q33: 2^31 (|f2_iq| + |f2_w| + |f2_wid| + |alpha2| + |lambda2| + |k2|) + 2^32 K2
  //        <= 2^63 - 1 - 2^31  <=>  (the sum of the six) + 2 K2 <= 2^32 - 2
  //   s2, Q41: 2^26 2^31 (dem2) + 2^31 (|alpha2| + |lambda2|) (em2, int2) <= 2^63 - 1 - 2^25
  //        <=> 2^26 + |alpha2| + |lambda2| <= 2^32 - 1   (alpha2 Q21, lambda2 Q13)
  //   acceleration bounds, Q44: 2^31 (|B/J| + |1/J| + |Kt/J|) <= 2^63 - 1 - 2^29
  //        <=> |B/J| + |1/J| + |Kt/J| <= 2^32 - 1
  //   model speed step, Q60: 2^31 (|tf| + |tf^2/2|) <= 2^63 - 1 - 2^39  <=>  ... <= 2^32 - 257
  //   current window's back EMF, Q50: |R| + |p psi| + |L/tf| <= 2^31 - 1 (FixedUqModelError::window)
  // (so the rounding add, 2^29 resp. 2^31, stays in range too). Checked exactly in uint64
  // (each side < 2^35). The default gains and motor use 2^30.70 of 2^32 - 1 and
  // 2^31.99 of 2^32 - 2 (test FixedStages.PasmcPlainSumsEqualTheHeldSums, which also
  // compares the two forms at every edge of the inputs).
  void bind_motor(const FixedMotor& m) {
    const auto mag = [](auto f) { return detail::magnitude(f.raw()); };
    const auto k_bound = [&](auto eps_max, Fixed<34> gam_max) {
      const std::uint64_t k = mag(eps_max) + mag(gam_max) / 8U + 1U;
      return k < detail::kTwo31 ? k : detail::kTwo31;
    };
    load1_ = 2U * (mag(m.R_over_L) + mag(alpha1_q18_) + mag(k1_)) + k_bound(eps1_max_, gam1_max_);
    load2_ = mag(m.f2_iq) + mag(m.f2_w) + mag(m.f2_wid) + mag(alpha2_q18_) + mag(lambda2_) + mag(k2_) +
             2U * k_bound(eps2_max_, gam2_max_);
    constexpr std::uint64_t two32 = std::uint64_t{1} << 32;
    load3_ = (std::uint64_t{1} << 26) + mag(alpha2_) + mag(lambda2_);
    load4_ = mag(m.B_over_J) + mag(m.inv_J) + mag(m.kt_over_J);
    load5_ = mag(tf_) + mag(half_tf2_);
    load6_ = mag(m.R) + mag(m.ppsi) + mag(m.L_over_tf);
    plain_sums_ = load1_ <= two32 - 1U && load2_ <= two32 - 2U && load3_ <= two32 - 1U && load4_ <= two32 - 1U &&
                  load5_ <= two32 - 257U && load6_ <= detail::kTwo31 - 1U;
    bound_motor_ = m;
  }
  bool plain_sums() const { return plain_sums_; }
  // s2 = dem2 + alpha2 em2 + lambda2 int2 (Eq. 25 + the integral term), one Q41 sum
  template <typename Sum>
  Accel surface2(Accel dem2, Speed em2, SatCounter& c) const {
    Sum s2;
    s2.add(dem2, c).mac(alpha2_, em2, c).mac(lambda2_, int2_, c);
    return s2.template result<15>(c);
  }
  // tf ym3 + tf^2/2 v2, the model speed's step, one Q60 sum rounded to Q20
  template <typename Sum>
  Speed model_speed_step(Jerk v2, SatCounter& c) const {
    Sum dy2;
    dy2.mac(tf_, ym3_, c).mac(half_tf2_, v2, c);
    return dy2.template result<20>(c);
  }
  void set_int2(Fixed<28> int2) { int2_ = int2; }  // test hook
  void set_ym3(Accel ym3) { ym3_ = ym3; }          // test hook
  // test hook: the law's states (s1, s2, eps, gam) as a step would leave them
  void set_sliding_state(Amp s1, Accel s2, ApS eps1, Jerk eps2, Fixed<34> gam1, Fixed<34> gam2) {
    s1_ = s1;
    s2_ = s2;
    eps1_ = eps1;
    eps2_ = eps2;
    gam1_ = gam1;
    gam2_ = gam2;
  }
  // the left sides of the proof's conditions (<= 2^32 - 1, - 2, - 1, - 1, - 257)
  std::uint64_t plain_load1() const { return load1_; }
  std::uint64_t plain_load2() const { return load2_; }
  std::uint64_t plain_load3() const { return load3_; }
  std::uint64_t plain_load4() const { return load4_; }
  std::uint64_t plain_load5() const { return load5_; }
  std::uint64_t plain_load6() const { return load6_; }

  FixedPasmcTelemetry telemetry() const {
    return {ym1_, ym2_, ym3_, last_v1_, last_v2_, s1_, s2_, eps1_, eps2_, gam1_, gam2_};
  }

  // The preview servo's gains as configure() quantised them, each in its own format
  // (its type's kFracBits): f(matrix, j, row, col, gain) for "Fe" and "Fz" (j = 0) and
  // the preview gains the step reads, "Fp" j < kMaxPreviewSteps. For tests/design: the
  // design tool's fixed-point header (firmware/core/generated/) must be these.
  template <typename Visitor>
  void for_each_preview_gain(Visitor&& f) const {
    f("Fe", 0, 0, 0, fe00_);
    f("Fe", 0, 0, 1, fe01_);
    f("Fe", 0, 1, 0, fe10_);
    f("Fe", 0, 1, 1, fe11_);
    f("Fz", 0, 0, 0, fz00_);
    f("Fz", 0, 0, 1, fz01_);
    f("Fz", 0, 0, 2, fz02_);
    f("Fz", 0, 1, 0, fz10_);
    f("Fz", 0, 1, 1, fz11_);
    f("Fz", 0, 1, 2, fz12_);
    for (std::size_t j = 0; j < kMaxPreviewSteps; ++j) {
      f("Fp", j, 0, 1, fp01_[j]);
      f("Fp", j, 1, 1, fp11_[j]);
    }
  }

  // The model's acceleration bounds under the current limit, Q14 (+-131072 rad/s^2):
  // +-Kt/J iq_limit - B/J ym2 - T_load/J (the bound adds the estimated load to Kt Imax / J).
  //
  // The two share -B/J ym2 - T/J: formed once (two products instead of four). Range
  // proof that the result equals the two three-term held sums hi = ((P + b) + t),
  // lo = ((-P + b) + t) for every input (test FixedStages.PasmcAccelBoundsEqualTheThreeTermSums,
  // every edge combination, under UBSan too): each term is an int32 x int32 product
  // (or its negation), |term| <= 2^62. Two such terms leave int64 only when both are
  // +2^62 (a sum >= -2^63 always fits below); then the exact three-term sum is
  // >= 2^63 - 2^62 = 2^62 and every held order gives >= 2^63 - 1 - 2^62: all of them
  // saturate the Q14 result (Q44 -> Q14 keeps int32 only within [-2^61 - 2^29,
  // 2^61 - 2^29)) to its maximum. Without an overflow every order is the exact sum.
  // What can differ is only the count of such a case (one held add more or fewer;
  // the saturated result is counted in every form).
  struct AccelBounds {
    Fixed<14> lo, hi;
  };
  static AccelBounds accel_bounds(const FixedMotor& m, Amp iq_limit, Speed ym2, Torque load, SatCounter& c) {
    return accel_bounds_with<Acc<44>>(m, iq_limit, ym2, load, c);
  }
  // the same with Sum's adds: Acc (held, above) or PlainSum where bind_motor's proof holds
  template <typename Sum>
  static AccelBounds accel_bounds_with(const FixedMotor& m, Amp iq_limit, Speed ym2, Torque load, SatCounter& c) {
    Sum common;
    common.msub(m.B_over_J, ym2, c).msub(m.inv_J, load, c);
    Sum hi = common;
    hi.mac(m.kt_over_J, iq_limit, c);
    Sum lo = common;
    lo.msub(m.kt_over_J, iq_limit, c);
    return {lo.template result<14>(c), hi.template result<14>(c)};
  }

 private:
  // The bounds in Q14, the model's acceleration in Q15: compared exactly.
  Jerk accel_bounded_rate(Jerk v2, Fixed<14> lo, Fixed<14> hi, SatCounter& c) const {
    const Accel next = add(ym3_, mul<15>(tf_, v2, c), c);
    if (std::int64_t{next.raw()} > 2 * std::int64_t{hi.raw()}) return mul<1>(sub(hi, rescale<14>(ym3_, c), c), inv_tf_, c);
    if (std::int64_t{next.raw()} < 2 * std::int64_t{lo.raw()}) return mul<1>(sub(lo, rescale<14>(ym3_, c), c), inv_tf_, c);
    return v2;
  }
  void adapt1(ApS phi1, SatCounter& c) {
    const Amp s_abs = abs(s1_, c);
    if (s_abs <= layer1_) return;
    eps1_ = clamp(add(eps1_, mul<12>(tf_keps1_, s_abs, c), c), ApS::zero(), eps1_max_);
    const Fixed<31> kp = mul<31>(k_gam1_, abs(phi1, c), c);
    const Fixed<36> ts = mul<36>(tf_, s_abs, c);
    gam1_ = clamp(add(gam1_, mul<34>(kp, ts, c), c), Fixed<34>::zero(), gam1_max_);
  }
  void adapt2(Jerk phi2, SatCounter& c) {
    const Accel s_abs = abs(s2_, c);
    if (s_abs <= layer2_) return;
    eps2_ = clamp(add(eps2_, mul<1>(tf_keps2_, s_abs, c), c), Jerk::zero(), eps2_max_);
    const Fixed<31> kp = mul<31>(k_gam2_, abs(phi2, c), c);
    const Fixed<28> ts = mul<28>(tf_, s_abs, c);
    gam2_ = clamp(add(gam2_, mul<34>(kp, ts, c), c), Fixed<34>::zero(), gam2_max_);
  }

  std::size_t m_steps_ = 0;
  Fixed<19> fe00_{}, fz00_{};
  Fixed<23> fe01_{}, fz01_{};
  Fixed<28> fz02_{};
  Fixed<5> fe10_{}, fz10_{};
  Fixed<9> fe11_{}, fz11_{};
  Fixed<14> fz12_{};
  Fixed<23> fp01_[kMaxPreviewSteps]{};
  Fixed<9> fp11_[kMaxPreviewSteps]{};
  Fixed<19> alpha1_{};
  Fixed<21> alpha2_{};
  Fixed<18> alpha1_q18_{}, alpha2_q18_{}, k1_{}, k2_{};  // the gains of the Q42 / Q33 sums
  bool plain_sums_ = false;                // bind_motor(): the range proof holds
  std::uint64_t load1_ = 0, load2_ = 0, load3_ = 0, load4_ = 0, load5_ = 0, load6_ = 0;  // its conditions' left sides
  FixedMotor bound_motor_{};               // the constants it holds for (the plain sums use these)
  Fixed<13> lambda2_{};
  Amp layer1_{};
  Accel layer2_{};
  Fixed<28> inv_layer1_{};
  Fixed<38> inv_layer2_{};
  Fixed<45> tf_keps1_{};
  Fixed<41> tf_keps2_{};
  Fixed<49> k_gam1_{};
  Fixed<59> k_gam2_{};
  ApS eps1_max_{};
  Jerk eps2_max_{};
  Fixed<34> gam1_max_{}, gam2_max_{};
  Speed em2_max_{};
  Fixed<45> tf_{};
  Fixed<59> half_tf2_{};
  Fixed<16> inv_tf_{};
  std::uint32_t n_ = 1;
  Amp ym1_{};
  Speed ym2_{};
  Accel ym3_{};
  Amp z1_prev_{};
  Speed z2_prev_{};
  Accel z3_prev_{};
  ApS v1_{};
  Jerk v2_{};
  std::int64_t v1_sum_ = 0, v2_sum_ = 0;  // raw sums of the fast steps' v
  ApS last_v1_{};
  Jerk last_v2_{};
  Fixed<34> int1_{};  // A s
  Fixed<28> int2_{};  // rad
  Amp s1_{};
  Accel s2_{};
  ApS eps1_{};
  Jerk eps2_{};
  Fixed<34> gam1_{}, gam2_{};
  FixedUqModelError uq_error_{};  // the current bound's measured model error
};

// ---- SMC ----------------------------------------------------------------------------

class FixedSmc {
 public:
  void configure(const SmcGains<float>& g, double tf, SatCounter& cfg) {
    const auto d = [](float x) { return static_cast<double>(x); };
    beta1_ = from_double<19>(d(g.beta1), cfg);
    beta2_ = from_double<21>(d(g.beta2), cfg);
    rho1_ = from_double<19>(d(g.rho1), cfg);
    rho2_ = from_double<19>(d(g.rho2), cfg);
    eta1_ = from_double<12>(d(g.eta1), cfg);
    eta2_ = from_double<1>(d(g.eta2), cfg);
    has_layer1_ = g.layer1_A > 0.0F;
    has_layer2_ = g.layer2_rad_s2 > 0.0F;
    inv_layer1_ = has_layer1_ ? from_double<28>(1.0 / d(g.layer1_A), cfg) : Fixed<28>::zero();
    inv_layer2_ = has_layer2_ ? from_double<38>(1.0 / d(g.layer2_rad_s2), cfg) : Fixed<38>::zero();
    tf_ = from_double<45>(tf, cfg);
  }
  void reset() {
    int1_ = Fixed<34>::zero();
    uq_error_.reset();
  }

  FixedVoltageCommand fast_step(const FixedMotor& m, const FixedFastInputs& in, Ohm weL, Amp id_ref, Speed omega_ref,
                                Accel domega_ref, Jerk ddomega_ref, SatCounter& c) {
    const FixedFl fl = fl_terms_fixed(m, in.id_A, in.iq_A, in.mech.omega_rad_s, c);
    const Amp e1 = sub(id_ref, in.id_A, c);
    const Speed e2 = sub(omega_ref, in.mech.omega_rad_s, c);
    const Accel de2 = sub(domega_ref, in.mech.accel_rad_s2, c);
    const Amp s1 = add(e1, mul<24>(beta1_, int1_, c), c);
    const Accel s2 = add(de2, mul<15>(beta2_, e2, c), c);
    const Unit sw1 = has_layer1_ ? sat_ratio(s1, inv_layer1_) : sign_unit(s1);
    const Unit sw2 = has_layer2_ ? sat_ratio(s2, inv_layer2_) : sign_unit(s2);
    // v1 = did (0) + beta1 e1 + rho1 s1 + eta1 sw1
    const ApS v1 = add(add(mul<12>(beta1_, e1, c), mul<12>(rho1_, s1, c), c), mul<12>(eta1_, sw1, c), c);
    const Jerk v2 = add(add(add(ddomega_ref, mul<1>(beta2_, de2, c), c), mul<1>(rho2_, s2, c), c),
                        mul<1>(eta2_, sw2, c), c);
    const Volt ud = mul<20>(sub(v1, fl.F1, c), m.L, c);
    const Volt uq = mul<20>(sub(v2, fl.F2, c), m.inv_G22, c);
    Volt uq_bounded = uq;
    const FixedUqWindow uq_window = uq_error_.window(m, in, weL, c);
    const bool current_limited = bound_uq_fixed(uq_window, uq_bounded, c);
    FixedVoltageCommand cmd = current_safe_command_fixed(ud, uq_bounded, uq_window, in.u_limit_V, c);
    uq_error_.applied(cmd.uq_V);
    cmd.demand_V = hypot_of(ud, uq, c);
    if (!cmd.limited && !current_limited) int1_ = add(int1_, mul<34>(tf_, e1, c), c);
    return cmd;
  }

 private:
  Fixed<19> beta1_{}, rho1_{}, rho2_{};
  Fixed<21> beta2_{};
  ApS eta1_{};
  Jerk eta2_{};
  bool has_layer1_ = false, has_layer2_ = false;
  Fixed<28> inv_layer1_{};
  Fixed<38> inv_layer2_{};
  Fixed<45> tf_{};
  Fixed<34> int1_{};
  FixedUqModelError uq_error_{};  // the current bound's measured model error
};

// ---- cascaded PI ------------------------------------------------------------------

class FixedCascadedPi {
 public:
  void configure(const PiGains<float>& g, double tf, double ts, SatCounter& cfg) {
    const auto d = [](float x) { return static_cast<double>(x); };
    speed_kp_ = from_double<31>(d(g.speed_kp_A_s_rad), cfg);
    speed_ki_ts_ = from_double<38>(d(g.speed_ki_A_rad) * ts, cfg);
    kp_pu_ = from_double<31>(d(g.current_kp_pu), cfg);
    ki_pu_tf_ = from_double<45>(d(g.current_ki_pu) * tf, cfg);
  }
  void reset(Amp iq, Volt ud, Volt uq) {
    speed_int_ = iq;
    iq_ref_ = iq;
    int_d_ = ud;
    int_q_ = uq;
  }
  void slow_step(Speed omega_ref, Speed omega, Amp iq_limit, SatCounter& c) {
    const Speed e = sub(omega_ref, omega, c);
    const Amp unclamped = add(mul<24>(speed_kp_, e, c), speed_int_, c);
    iq_ref_ = clamp(unclamped, neg(iq_limit, c), iq_limit);
    const bool winding = (unclamped != iq_ref_) && (sign_int(e) == sign_int(unclamped));
    if (!winding) speed_int_ = add(speed_int_, mul<24>(speed_ki_ts_, e, c), c);
  }
  FixedVoltageCommand fast_step(const FixedFastInputs& in, Amp id_ref, Volt vdc, SatCounter& c) {
    const Fixed<24> kp = mul<24>(kp_pu_, vdc, c);      // V/A
    const Fixed<36> ki_tf = mul<36>(ki_pu_tf_, vdc, c);  // V/A per step
    const Amp iq_ref = clamp(iq_ref_, neg(in.iq_limit_A, c), in.iq_limit_A);
    const Amp ed = sub(id_ref, in.id_A, c);
    const Amp eq = sub(iq_ref, in.iq_A, c);
    const Volt ud = add(mul<20>(kp, ed, c), int_d_, c);
    const Volt uq = add(mul<20>(kp, eq, c), int_q_, c);
    FixedVoltageCommand cmd = limited_command_fixed(ud, uq, in.u_limit_V, c);
    if (!cmd.limited) {
      int_d_ = add(int_d_, mul<20>(ki_tf, ed, c), c);
      int_q_ = add(int_q_, mul<20>(ki_tf, eq, c), c);
    }
    return cmd;
  }

 private:
  Fixed<31> speed_kp_{};
  Fixed<38> speed_ki_ts_{};
  Fixed<31> kp_pu_{};
  Fixed<45> ki_pu_tf_{};
  Amp speed_int_{}, iq_ref_{};
  Volt int_d_{}, int_q_{};
};

// ---- field weakening ----------------------------------------------------------------

class FixedFieldWeakening {
 public:
  void configure(const DriveLimits<float>& lim, const FieldWeakening<float>::Gains& g, double ts, SatCounter& cfg) {
    fraction_ = from_double<30>(static_cast<double>(lim.fw_voltage_fraction), cfg);
    id_min_ = from_double<24>(static_cast<double>(lim.id_fw_min_A), cfg);
    trim_rate_ts_ = from_double<31>(static_cast<double>(g.trim_rate_A_per_Vs) * ts, cfg);
  }
  void reset() { trim_ = Amp::zero(); }

  // integrate = false: the feedforward only (reset_steady, the float's period 0).
  Amp update(const FixedMotor& m, Speed omega, Amp iq, Volt u_demand, Volt u_limit, bool integrate, SatCounter& c) {
    const Volt target = mul<20>(fraction_, u_limit, c);
    const Ohm weL = mul<26>(m.pL, omega, c);
    Acc<52> aa;
    aa.mac(m.R, m.R, c).mac(weL, weL, c);
    const Fixed<24> a = aa.result<24>(c);               // Ohm^2
    const Volt wpsi = mul<20>(m.ppsi, omega, c);        // V
    const Fixed<16> half_b = mul<16>(weL, wpsi, c);
    const Fixed<16> b = add(half_b, half_b, c);  // V Ohm
    Acc<50> rq_acc;
    rq_acc.mac(m.R, iq, c).add(wpsi, c);
    const Volt rq = rq_acc.result<20>(c);
    const Volt weLiq = mul<20>(weL, iq, c);
    Acc<40> cc;
    cc.mac(weLiq, weLiq, c).mac(rq, rq, c).msub(target, target, c);
    const Fixed<12> cq = cc.result<12>(c);  // V^2
    Amp id_ff = Amp::zero();
    if (cq.raw() > 0 && a.raw() > 0) {
      // disc = b^2 - 4 a c in Q32: b^2 exact (Q32), 4 a c = a c (Q36) / 4
      const std::int64_t b2 = detail::product(b.raw(), b.raw());
      const std::int64_t ac4 = detail::round_shift_i64(detail::product(a.raw(), cq.raw()), 2);
      const std::int64_t disc = b2 - ac4;
      const Fixed<24> two_a = add(a, a, c);
      Fixed<16> num = neg(b, c);
      if (disc > 0) {
        const Fixed<16> root = Fixed<16>::from_raw(detail::sqrt_round_u64(static_cast<std::uint64_t>(disc), c));
        num = add(num, root, c);
      }
      id_ff = div<24>(num, two_a, c);
    }
    if (integrate) {
      trim_ = sub(trim_, mul<24>(trim_rate_ts_, sub(u_demand, target, c), c), c);
    }
    const Amp lo = sub(id_min_, id_ff, c);
    trim_ = clamp(trim_, lo, neg(id_ff, c));
    return clamp(add(id_ff, trim_, c), id_min_, Amp::zero());
  }

 private:
  Fixed<30> fraction_{};
  Amp id_min_{};
  Fixed<31> trim_rate_ts_{};
  Amp trim_{};
};

// ---- the drive ---------------------------------------------------------------------

class FixedDrive {
 public:
  void configure(const DriveConfig<float>& c) {
    cfg_ = c;
    n_ = FixedDriveCounters{};
    SatCounter& k = n_.config;
    const MotorModel<float>& mf = c.motor;
    const double tf = static_cast<double>(c.pwm_period_s);
    const double ts = tf * static_cast<double>(c.slow_divider);
    const double p = static_cast<double>(mf.pole_pairs);
    m_ = make_fixed_motor(mf, tf, k);
    imax2_ = from_double<18>(static_cast<double>(c.limits.current_max_A) * static_cast<double>(c.limits.current_max_A), k);
    vlim_k_ = from_double<30>(0.577350269189625764509 * static_cast<double>(c.limits.modulation_margin), k);
    xy_max_ = from_double<20>(static_cast<double>(c.limits.xy_voltage_max_V), k);
    xy_min_ = neg(xy_max_, k);
    xy_kp_.set(from_double<24>(static_cast<double>(c.xy.kp_V_A), k));
    xy_ki_tf_ = from_double<31>(static_cast<double>(c.xy.ki_V_As) * tf, k);
    half_tf_ = from_double<46>(0.5 * tf, k);
    delay_a_ = from_double<30>(1.0 - tf * static_cast<double>(mf.R_ohm) / static_cast<double>(mf.L_H), k);
    delay_b_ = from_double<34>(tf / static_cast<double>(mf.L_H), k);
    delay_c_ = from_double<34>(tf * p * static_cast<double>(mf.psi_Wb) / static_cast<double>(mf.L_H), k);
    tf_p_.set(from_double<40>(tf * p, k));
    constexpr double two_pi = 6.28318530717958647692;
    ahead_turns_ = from_double<45>((c.compensate_pwm_delay ? 1.5 : 0.5) * p * tf / two_pi, k);
    pole_pairs_ = static_cast<std::uint32_t>(mf.pole_pairs + 0.5F);
    bind_plain_sums();
    map_.configure(c.pump, k);
    const double shaping_pole = exp_of(-ts / static_cast<double>(c.shaping_time_constant_s));
    const auto lead = static_cast<std::size_t>(round_to_int(static_cast<double>(c.reference_lead_s) / ts));
    const std::size_t mprev = c.controller == ControllerKind::kPasmc ? c.preview.preview_steps : 0;
    ref_.configure(mprev, lead, shaping_pole, ts, map_, c.preview.preview_steps, k);
    observer_.configure(exp_of(-two_pi * static_cast<double>(c.observer_bandwidth_hz) * tf), tf, k);
    pasmc_.configure(c.preview, c.pasmc, tf, c.slow_divider, k);
    pasmc_.bind_motor(m_);  // the range proof of its plain sums (FixedPasmc::bind_motor)
    smc_.configure(c.smc, tf, k);
    pi_.configure(c.pi, tf, ts, k);
    fw_.configure(c.limits, c.fw, ts, k);
    five_.configure(c, k);
    open_phase_ = -1;
  }

  // Post-fault operation on five phases (fixed_five_phase.hpp), as Drive<T>::set_open_phase:
  // phase 0..5 (a1 b1 c1 a2 b2 c2) open, or -1 (any other value) for six phases. Integer only.
  void set_open_phase(int phase) {
    open_phase_ = (phase >= 0 && phase < kPhases) ? phase : -1;
    if (open_phase_ >= 0) five_.set_open_phase(open_phase_);
  }
  int open_phase() const { return open_phase_; }

  void reset_steady(Flow flow, const FixedSensorInputs& s) {
    SatCounter& c = n_.measure;
    ref_.reset(flow);
    const Speed omega = map_.speed_rad_s(flow, n_.reference);
    const Angle theta_e{s.theta_m.turns_u32 * pole_pairs_};
    Amp alpha, beta, x, y;
    vsd(s.i_phase_A, alpha, beta, x, y, c);
    const Amp iq = park(alpha, beta, sin_cos(theta_e), c).q;
    Acc<44> dist;
    dist.msub(m_.kt_over_J, iq, c).mac(m_.B_over_J, omega, c);
    observer_.reset(s.theta_m, omega, dist.result<15>(c));
    fw_.reset();
    const Volt vlim = mul<20>(vlim_k_, s.vdc_V, c);
    id_ref_ = fw_.update(m_, omega, iq, Volt::zero(), vlim, false, n_.slow_loop);
    const Ohm weL = mul<26>(m_.pL, omega, c);
    Acc<50> ud0;
    ud0.mac(m_.R, id_ref_, c).msub(weL, iq, c);
    const Acc<50> uq0 = back_emf_q(m_, weL, id_ref_, iq, omega, c);
    pasmc_.reset(id_ref_, omega, Accel::zero());
    smc_.reset();
    u_prev_d_ = ud0.result<20>(c);
    u_prev_q_ = uq0.result<20>(c);
    pi_.reset(iq, u_prev_d_, u_prev_q_);
    xy_int_x_ = xy_int_y_ = Volt::zero();
    u_demand_sum_ = iq_sum_ = 0;
    tick_in_period_ = 0;
    ref_.window(window_, n_.reference);
  }

  void step(const FixedSensorInputs& s, const FixedDriveCommand& cmd, FixedDriveOutput& out) {
    // measurements
    SatCounter& cm = n_.measure;
    Amp ialpha, ibeta, ix, iy;
    vsd(s.i_phase_A, ialpha, ibeta, ix, iy, cm);
    const Angle theta_e{s.theta_m.turns_u32 * pole_pairs_};
    const SinCosQ30 sc = sin_cos(theta_e);
    const Dq idq = park(ialpha, ibeta, sc, cm);
    const Accel known_accel = plain_.known_accel ? known_accel_with<PlainSum<44>>(m_, idq.q, observer_.omega(), cm)
                                                 : known_accel_with<Acc<44>>(m_, idq.q, observer_.omega(), cm);
    const FixedMech mech = observer_.update(s.theta_m, known_accel, m_, n_.observer);
    const Volt vlim_set = mul<20>(vlim_k_, s.vdc_V, cm);

    // x-y currents to zero
    SatCounter& cx = n_.xy;
    Volt ux = add(neg(xy_kp_.mul_by<20>(ix, cx), cx), xy_int_x_, cx);
    Volt uy = add(neg(xy_kp_.mul_by<20>(iy, cx), cx), xy_int_y_, cx);
    const Volt ok_x = clamp(ux, xy_min_, xy_max_);
    const Volt ok_y = clamp(uy, xy_min_, xy_max_);
    // five phases: the six-phase PI's integrators hold (its output is replaced below)
    const bool six = open_phase_ < 0;
    if (six && ok_x == ux) xy_int_x_ = sub(xy_int_x_, mul<20>(xy_ki_tf_, ix, cx), cx);
    if (six && ok_y == uy) xy_int_y_ = sub(xy_int_y_, mul<20>(xy_ki_tf_, iy, cx), cx);
    ux = ok_x;
    uy = ok_y;
    // five phases: x-y set after the d-q voltage is known (below), budget of the last step
    const Volt u_xy = six ? hypot_of(ux, uy, cx) : five_.budget_V();

    // the state the current loop works on
    SatCounter& cd = n_.delay;
    FixedFastInputs in{};
    in.id_A = idq.d;
    in.iq_A = idq.q;
    in.mech = mech;
    if (cfg_.compensate_pwm_delay) {
      // id + tf/L (u_d - R id + we L iq) as one sum, rounded once:
      //   (1 - tf R/L) id + (tf/L) u_d + (tf p omega) iq,
      // and iq + tf/L (u_q - R iq - we L id - p psi omega) as
      //   (1 - tf R/L) iq + (tf/L) u_q - (tf p omega) id - (tf p psi/L) omega,
      // every product in Q54 (held and counted beyond int64, as every Acc).
      // plain int64 sums where bind_plain_sums()' range proof holds, else held (Acc)
      const Dq next = plain_.delay ? predicted_currents_with<PlainSum<54>>(idq, u_prev_d_, u_prev_q_, mech.omega_rad_s, cd)
                                   : predicted_currents_with<Acc<54>>(idq, u_prev_d_, u_prev_q_, mech.omega_rad_s, cd);
      in.id_A = next.d;
      in.iq_A = next.q;
      const Accel accel_next = add(mech.accel_rad_s2, mul<15>(m_.kt_over_J, sub(in.iq_A, idq.q, cd), cd), cd);
      const Speed dw = plain_.speed_step ? speed_step_with<PlainSum<61>>(mech.accel_rad_s2, accel_next, cd)
                                         : speed_step_with<Acc<61>>(mech.accel_rad_s2, accel_next, cd);
      in.mech.omega_rad_s = add(mech.omega_rad_s, dw, cd);
      in.mech.accel_rad_s2 = accel_next;
    }
    in.u_limit_V = sub(vlim_set, u_xy, cd);
    const Amp2 room = sub(six ? imax2_ : five_.current_max2(), mul<18>(in.id_A, in.id_A, cd), cd);
    in.iq_limit_A = room.raw() > 0 ? sqrt_of<24>(room, cd) : Amp::zero();
    // the controllers' own weL at the (predicted) speed they see
    const Ohm weL_in = mul<26>(m_.pL, in.mech.omega_rad_s, cd);

    SatCounter& cc = n_.current_loop;
    FixedVoltageCommand u{};
    switch (cfg_.controller) {
      case ControllerKind::kPasmc:
        u = pasmc_.fast_step(m_, in, weL_in, cc);
        break;
      case ControllerKind::kSmc:
        u = smc_.fast_step(m_, in, weL_in, id_ref_, window_.omega_rad_s[0], window_.omega_dot_rad_s2,
                           window_.omega_ddot_rad_s3, cc);
        break;
      case ControllerKind::kPi:
      default:
        u = pi_.fast_step(in, id_ref_, s.vdc_V, cc);
        break;
    }
    if (!cmd.enable) u = FixedVoltageCommand{Volt::zero(), Volt::zero(), Volt::zero(), false};
    u_prev_d_ = u.ud_V;
    u_prev_q_ = u.uq_V;

    // inverse Park at the middle of the period the duties apply in, SVPWM
    SatCounter& cmo = n_.modulator;
    const Angle theta_apply = angle_add(theta_e, angle_from_turns(mul<32>(ahead_turns_, mech.omega_rad_s, cmo)));
    const SinCosQ30 sca = sin_cos(theta_apply);
    // Plain int64 sums in Q50 (no overflow possible): |sin|, |cos|, |axis coefficients|
    // <= 2^30 and |raw| <= 2^31; a rotation pair c a - s b has |.| <= sqrt(c^2 + s^2)
    // sqrt(a^2 + b^2) <= 2^30.5 2^31, so the inverse Park sums stay below 2^61.5 and
    // the four-term phase sums (two such pairs) below 2^62.5.
    const auto p = [](Volt v, Unit k) { return detail::product(v.raw(), k.raw()); };
    const Volt valpha = Volt::from_raw(detail::round_shift_c<30>(p(u.ud_V, sca.c) - p(u.uq_V, sca.s), cmo));
    const Volt vbeta = Volt::from_raw(detail::round_shift_c<30>(p(u.ud_V, sca.s) + p(u.uq_V, sca.c), cmo));
    if (!six) five_step(ialpha, ibeta, ix, iy, valpha, vbeta, mech.omega_rad_s, sca, cmd.enable, ux, uy);
    // The phase sums of the axis tables (kCos1/kSin1 alpha-beta, kCos5/kSin5 x-y),
    // grouped by their equal coefficients: the same exact integers as the four-product
    // form. P, Q, S, T are sums of two int32 (|.| <= 2^32); each phase sum is one of
    // the pairs of the comment above, below 2^62.5.
    const std::int64_t P = std::int64_t{valpha.raw()} + ux.raw();
    const std::int64_t Q = std::int64_t{vbeta.raw()} - uy.raw();
    const std::int64_t S = std::int64_t{valpha.raw()} - ux.raw();
    const std::int64_t T = std::int64_t{vbeta.raw()} + uy.raw();
    const std::int64_t half_p = P * kHalf;
    const std::int64_t r_q = Q * kR;
    const std::int64_t r_s = S * kR;
    const std::int64_t half_t = T * kHalf;
    Volt v_phase[kPhases];
    v_phase[0] = Volt::from_raw(detail::saturate(P, cmo));  // P 2^30 2^-30
    v_phase[1] = Volt::from_raw(detail::round_shift_c<30>(r_q - half_p, cmo));
    v_phase[2] = Volt::from_raw(detail::round_shift_c<30>(-half_p - r_q, cmo));
    v_phase[3] = Volt::from_raw(detail::round_shift_c<30>(r_s + half_t, cmo));
    v_phase[4] = Volt::from_raw(detail::round_shift_c<30>(half_t - r_s, cmo));
    v_phase[5] = Volt::from_raw(detail::saturate(-T, cmo));
    const bool clamped = svpwm(v_phase, s.vdc_V, out.duty, cmo);
    out.enable = cmd.enable;

    // slow-loop bookkeeping
    u_demand_sum_ += u.demand_V.raw();
    iq_sum_ += idq.q.raw();
    // the position in the slow period as a counter that restarts with it: no division per step,
    // and no phase jump where a free-running count would wrap (2^32 periods, 60 h at 20 kHz,
    // where 2^32 is not a multiple of the divider); the application counts the same way
    const bool slow_tick = tick_in_period_ == cfg_.slow_divider - 1U;
    if (slow_tick) slow_step(mech, cmd, in.iq_limit_A, vlim_set);
    tick_in_period_ = tick_in_period_ + 1U >= cfg_.slow_divider ? 0U : tick_in_period_ + 1U;

    // field by field: a braced temporary is built on the stack and copied by memcpy
    tel_.id_A = idq.d;
    tel_.iq_A = idq.q;
    tel_.ix_A = ix;
    tel_.iy_A = iy;
    tel_.omega_rad_s = mech.omega_rad_s;
    tel_.accel_rad_s2 = mech.accel_rad_s2;
    tel_.load_torque_Nm = mech.load_torque_Nm;
    tel_.id_ref_A = id_ref_;
    tel_.omega_ref_rad_s = window_.omega_rad_s[0];
    tel_.shaped_flow_m3_s = window_.shaped_now_m3_s;
    tel_.ud_V = u.ud_V;
    tel_.uq_V = u.uq_V;
    tel_.ux_V = ux;
    tel_.uy_V = uy;
    tel_.u_demand_V = u.demand_V;
    tel_.u_limit_V = in.u_limit_V;
    tel_.voltage_limited = u.limited;
    tel_.duty_clamped = clamped;
    tel_.slow_tick = slow_tick;
  }

  const FixedDriveTelemetry& telemetry() const { return tel_; }
  FixedPasmcTelemetry pasmc_telemetry() const { return pasmc_.telemetry(); }
  const FixedPasmc& pasmc() const { return pasmc_; }  // its configured gains (for_each_preview_gain)
  const FixedDriveCounters& counters() const { return n_; }
  const DriveConfig<float>& config() const { return cfg_; }
  std::size_t preview_steps() const { return ref_.preview_steps(); }

  // The measurement and modulation stages (static: the unit tests call them too).
  struct Dq {
    Amp d, q;
  };

  // The drive's own sums (issue 10, sixth round), each as Acc (held, counted) or as PlainSum
  // where bind_plain_sums()' range proof holds for the configured constants (plain_sums()).
  // Kt/J iq - B/J omega, the known acceleration, Q44 -> Q15
  template <typename Sum>
  static Accel known_accel_with(const FixedMotor& m, Amp iq, Speed omega, SatCounter& c) {
    Sum ka;
    ka.mac(m.kt_over_J, iq, c).msub(m.B_over_J, omega, c);
    return ka.template result<15>(c);
  }
  // The PWM-delay prediction of id, iq at t_k+1, one Q54 sum per axis rounded once:
  //   (1 - tf R/L) id + (tf/L) u_d + (tf p omega) iq,
  //   (1 - tf R/L) iq + (tf/L) u_q - (tf p omega) id - (tf p psi/L) omega
  template <typename Sum>
  Dq predicted_currents_with(Dq i, Volt ud_prev, Volt uq_prev, Speed omega, SatCounter& c) const {
    const Fixed<30> tf_pw = tf_p_.mul_by<30>(omega, c);  // tf p omega
    Sum nd;
    nd.mac(delay_a_, i.d, c).mac(delay_b_, ud_prev, c).mac(tf_pw, i.q, c);
    Sum nq;
    nq.mac(delay_a_, i.q, c).mac(delay_b_, uq_prev, c).msub(tf_pw, i.d, c).msub(delay_c_, omega, c);
    return {nd.template result<24>(c), nq.template result<24>(c)};
  }
  // tf/2 (accel + accel_next), the predicted speed step, Q61 -> Q20
  template <typename Sum>
  Speed speed_step_with(Accel accel, Accel accel_next, SatCounter& c) const {
    Sum dw;
    dw.mac(half_tf_, accel, c).mac(half_tf_, accel_next, c);
    return dw.template result<20>(c);
  }
  // Which of them run plain, and the left sides of their conditions (bind_plain_sums)
  struct PlainSums {
    bool known_accel = false, delay = false, speed_step = false;
    std::uint64_t load_known_accel = 0, load_delay = 0, load_speed_step = 0;
  };
  const PlainSums& plain_sums() const { return plain_; }
  const FixedSpeedObserver& observer() const { return observer_; }
  const FixedMotor& motor() const { return m_; }  // the motor's constants as configured
  // the FoldedGain constants (the observer's l_theta, l_omega; x-y kp, tf p) all folded
  bool gains_folded() const { return observer_.gains_folded() && xy_kp_.folded() && tf_p_.folded(); }
  // test hook: every sum of the stages above (and the observer's) held and every FoldedGain
  // unfolded: the checked forms, as without the proofs
  void force_checked_forms() {
    plain_.known_accel = plain_.delay = plain_.speed_step = false;
    observer_.force_checked_forms();
    xy_kp_.unfold();
    tf_p_.unfold();
  }

  // Phase axes (vsd.hpp), Q30, and the same divided by 3 (the VSD's amplitude-invariant
  // factor), Q31.
  static constexpr std::int32_t kOne = 1 << 30;
  static constexpr std::int32_t kHalf = 1 << 29;
  static constexpr std::int32_t kR = 929887697;  // round(sqrt(3)/2 2^30)
  static constexpr Unit kCos1[kPhases] = {Unit::from_raw(kOne), Unit::from_raw(-kHalf), Unit::from_raw(-kHalf),
                                          Unit::from_raw(kR),   Unit::from_raw(-kR),    Unit::from_raw(0)};
  static constexpr Unit kSin1[kPhases] = {Unit::from_raw(0),    Unit::from_raw(kR),    Unit::from_raw(-kR),
                                          Unit::from_raw(kHalf), Unit::from_raw(kHalf), Unit::from_raw(-kOne)};
  static constexpr Unit kCos5[kPhases] = {Unit::from_raw(kOne), Unit::from_raw(-kHalf), Unit::from_raw(-kHalf),
                                          Unit::from_raw(-kR),  Unit::from_raw(kR),     Unit::from_raw(0)};
  static constexpr Unit kSin5[kPhases] = {Unit::from_raw(0),     Unit::from_raw(-kR),   Unit::from_raw(kR),
                                          Unit::from_raw(kHalf), Unit::from_raw(kHalf), Unit::from_raw(-kOne)};
  using Q31 = Fixed<31>;
  static constexpr std::int32_t kT = 715827883;  // round(2^31 / 3)
  static constexpr std::int32_t kS = 357913941;  // round(2^31 / 6)
  static constexpr std::int32_t kRt = 619925131;  // round(sqrt(3)/6 2^31)
  static constexpr Q31 kCos1_3[kPhases] = {Q31::from_raw(kT),  Q31::from_raw(-kS), Q31::from_raw(-kS),
                                           Q31::from_raw(kRt), Q31::from_raw(-kRt), Q31::from_raw(0)};
  static constexpr Q31 kSin1_3[kPhases] = {Q31::from_raw(0),  Q31::from_raw(kRt), Q31::from_raw(-kRt),
                                           Q31::from_raw(kS), Q31::from_raw(kS),  Q31::from_raw(-kT)};
  static constexpr Q31 kCos5_3[kPhases] = {Q31::from_raw(kT),   Q31::from_raw(-kS), Q31::from_raw(-kS),
                                           Q31::from_raw(-kRt), Q31::from_raw(kRt), Q31::from_raw(0)};
  static constexpr Q31 kSin5_3[kPhases] = {Q31::from_raw(0),  Q31::from_raw(-kRt), Q31::from_raw(kRt),
                                           Q31::from_raw(kS), Q31::from_raw(kS),   Q31::from_raw(-kT)};

  // VSD of the six phase currents (amplitude invariant, 1/3 folded into the
  // coefficients): one rounding per component.
  static void vsd(const Amp (&ph)[kPhases], Amp& alpha, Amp& beta, Amp& x, Amp& y, SatCounter& c) {
    // The sums of the coefficient tables, grouped by their equal coefficients (the
    // same exact integers, so the same result as the 24-product form): kT = 2^31/3,
    // kS = 2^31/6, kRt = 2^31 sqrt(3)/6, |raw| <= 2^31; |A| <= (kT + 2 kS) 2^31 =
    // (2/3) 2^62, |B| <= 2 kRt 2^31 = 0.58 2^62, the same for C and D: every sum
    // below stays within 1.25 2^62 < 2^63.
    const auto p = [](std::int32_t k, Amp i) { return std::int64_t{k} * i.raw(); };  // k a constant: GCC picks the product
    const std::int64_t A = p(kT, ph[0]) - p(kS, ph[1]) - p(kS, ph[2]);
    const std::int64_t B = p(kRt, ph[3]) - p(kRt, ph[4]);
    const std::int64_t C = p(kS, ph[3]) + p(kS, ph[4]) - p(kT, ph[5]);
    const std::int64_t D = p(kRt, ph[1]) - p(kRt, ph[2]);
    const std::int64_t a = A + B, xx = A - B, b = D + C, yy = C - D;
    alpha = Amp::from_raw(detail::round_shift_c<31>(a, c));
    beta = Amp::from_raw(detail::round_shift_c<31>(b, c));
    x = Amp::from_raw(detail::round_shift_c<31>(xx, c));
    y = Amp::from_raw(detail::round_shift_c<31>(yy, c));
  }
  // th: sin_cos's result (|s|, |c| <= 2^30; the step and reset_steady pass nothing else).
  // Plain int64 sums in Q54, no held add: sin_cos's results are within [-2^30, 2^30]
  // (clamped there), |raw| <= 2^31, so each product is within 2^61 and each two-term
  // sum within 2^62 (the same exact integers as the held Acc<54> form, which never held).
  static Dq park(Amp alpha, Amp beta, const SinCosQ30& th, SatCounter& c) {
    const std::int64_t d = std::int64_t{alpha.raw()} * th.c.raw() + std::int64_t{beta.raw()} * th.s.raw();
    const std::int64_t q = std::int64_t{beta.raw()} * th.c.raw() - std::int64_t{alpha.raw()} * th.s.raw();
    return {Amp::from_raw(detail::round_shift_c<30>(d, c)), Amp::from_raw(detail::round_shift_c<30>(q, c))};
  }

  // Min-max zero sequence per three-phase set; duty = 1/2 + (v + offset) / vdc, clamped to [0, 1].
  //
  // One saturation per phase, at the stage's output (the clamp), instead of one per
  // operation; the ranges in between are proven, not checked (tests/firmware/
  // test_fixed_drive.cpp SvpwmEqualsThePerOperationForm at every edge, under UBSan too):
  //   v[k] int32, vmin <= v <= vmax: sum = vmax + vmin, |sum| <= 2^32 in int64;
  //   offset = round(-sum / 2) (ties up) leaves int32 only for sum <= -2^32 + 1, that is
  //     vmin = INT32_MIN and vmax <= INT32_MIN + 1 (saturated to INT32_MAX and counted, as
  //     before); otherwise |v + offset| <= (vmax - vmin) / 2 + 1/2 <= 2^31, and for the
  //     saturated cases v + offset is -1 or 0:
  //     x = v + offset held in int64, |x| <= 2^31;
  //   inv = 1/vdc in Q36, 0 <= inv <= 2^31 - 1 (saturated and counted in the reciprocal);
  //   |x inv| <= 2^62 (computed as v inv + offset inv, see below), rounded to Q30
  //   (shift 26, + 2^25: no overflow), |r| <= 2^36; d = 2^29 + r, |d| < 2^37: int64,
  //   then clamped to [0, 2^30] (in 32 bits when d fits int32, else by its sign).
  // The duties and the clamp flag equal the per-operation form's (saturating add, mul,
  // add, then the clamp) for every input: a saturated intermediate there lies on the
  // same side of [0, 1] as the exact value here. What is counted: `saturated` once per
  // phase whose exact duty leaves int32 before the clamp (the per-operation form counted
  // each saturated operation; both are zero in the nominal cases).
  static bool svpwm(const Volt (&v)[kPhases], Volt vdc, Unit (&duty)[kPhases], SatCounter& c) {
    std::int32_t inv_vdc = 0;
    if (vdc.raw() <= 0) {
      detail::bump(c.div_by_zero);
    } else {
      const std::uint64_t q = detail::recip_q56_round(static_cast<std::uint32_t>(vdc.raw()));
      inv_vdc = detail::from_sign_magnitude(false, q, c);
    }
    bool clamped = false;
    for (int set = 0; set < 2; ++set) {
      const int b = 3 * set;
      const Volt vmax = max(max(v[b], v[b + 1]), v[b + 2]);
      const Volt vmin = min(min(v[b], v[b + 1]), v[b + 2]);
      // offset = -(vmax + vmin) / 2, rounded once (ties up): a shift, no division
      const std::int64_t sum = std::int64_t{vmax.raw()} + vmin.raw();
      const std::int32_t offset = detail::round_shift_c<1>(-sum, c);
      // (v + offset) inv as v inv + offset inv: two 32 x 32 products (SMULL), each
      // |.| <= 2^62, whose exact sum is (v + offset) inv, |.| <= 2^62: the int64 add
      // cannot overflow; offset inv once per set.
      const std::int64_t offset_inv = detail::product(offset, inv_vdc);
      for (int k = 0; k < 3; ++k) {
        const std::int64_t p = detail::product(v[b + k].raw(), inv_vdc) + offset_inv;
        // t = p + 2^25 + kHalf 2^26 (|p| <= 2^62: no overflow), dd = floor(t 2^-26) (ties up):
        // kHalf added before the shift (a multiple of 2^26: the same floor). The common case,
        // dd within [0, 1] (0 <= t < (kOne + 1) 2^26), is one unsigned 64-bit compare and
        // the low word of the shift; the rest (clamped, or beyond int32) as before.
        const std::int64_t t = p + ((std::int64_t{1} << 25) + (std::int64_t{kHalf} << 26));
        std::int32_t dc = 0;
        if (static_cast<std::uint64_t>(t) < ((std::uint64_t{kOne} + 1U) << 26)) {
          dc = static_cast<std::int32_t>(static_cast<std::uint64_t>(t) >> 26);
        } else {
          // dd = floor(t 2^-26) < 0 or > kOne: the clamp acts. dd leaves int32 exactly when
          // t's high word lies outside [-2^25, 2^25) (saturate_shifted's test), and dd has
          // t's sign: no 64-bit shift on this path either
          clamped = true;
          if (!detail::shifted_fits_int32<26>(static_cast<std::uint64_t>(t))) detail::bump(c.saturated);  // beyond int32 before the clamp
          dc = t < 0 ? 0 : kOne;
        }
        duty[b + k] = Unit::from_raw(dc);
      }
    }
    return clamped;
  }

 private:
  // The range proof of the drive's plain sums, checked once at configure() for the
  // configured constants (raw values); a sum whose condition fails runs held (Acc),
  // exact or counted. Every variable factor is an int32 of any value (|x| <= 2^31),
  // except tf_pw = round(tf_p omega 2^-30), |tf_pw| <= T = min(2 |tf_p|, 2^31) (|omega|
  // <= 2^31 and the bound an integer: no rounding passes it; the saturation keeps it).
  // Every partial sum is within 2^31 times the load (the sum of the term bounds in
  // units of 2^31), and the load must be <= detail::plain_sum_limit<D>() (2^31 load <=
  // 2^63 - 2^D, the rounding add included):
  //   known acceleration, Q44 -> Q15 (D 29):  |Kt/J| + |B/J|                 <= 2^32 - 1
  //   predicted id, iq, Q54 -> Q24 (D 30):    |1 - tf R/L| + |tf/L| + T + |tf p psi/L| <= 2^32 - 1
  //                                          (iq's sum; id's has every term but the last)
  //   speed step, Q61 -> Q20 (D 41):          2 |tf/2|                        <= 2^32 - 2^10
  // The default motor at 50 us: 2^29.5, 2^31.13, 2^31.71 (test FixedStages.DrivePlainSumsEqualTheHeldSums).
  void bind_plain_sums() {
    const auto mag = [](auto f) { return detail::magnitude(f.raw()); };
    const std::uint64_t t_bound = 2U * mag(tf_p_.value()) < detail::kTwo31 ? 2U * mag(tf_p_.value()) : detail::kTwo31;
    plain_ = PlainSums{};
    plain_.load_known_accel = mag(m_.kt_over_J) + mag(m_.B_over_J);
    plain_.load_delay = mag(delay_a_) + mag(delay_b_) + t_bound + mag(delay_c_);
    plain_.load_speed_step = 2U * mag(half_tf_);
    plain_.known_accel = plain_.load_known_accel <= detail::plain_sum_limit<29>();
    plain_.delay = plain_.load_delay <= detail::plain_sum_limit<30>();
    plain_.speed_step = plain_.load_speed_step <= detail::plain_sum_limit<41>();
  }

  void slow_step(const FixedMech& mech, const FixedDriveCommand& cmd, Amp iq_limit, Volt vlim) {
    SatCounter& cr = n_.reference;
    SatCounter& cs = n_.slow_loop;
    ref_.push(cmd.flow_at_horizon_m3_s, cr);
    ref_.window(window_, cr);
    const Amp iq_mean = mean_of<24>(iq_sum_, cfg_.slow_divider, cs);
    const Volt ud_mean = mean_of<20>(u_demand_sum_, cfg_.slow_divider, cs);
    id_ref_ = fw_.update(m_, mech.omega_rad_s, iq_mean, ud_mean, vlim, true, cs);
    u_demand_sum_ = iq_sum_ = 0;
    switch (cfg_.controller) {
      case ControllerKind::kPasmc:
        pasmc_.slow_step(window_, id_ref_, cs);
        break;
      case ControllerKind::kPi:
        pi_.slow_step(window_.omega_rad_s[0], mech.omega_rad_s, iq_limit, cs);
        break;
      case ControllerKind::kSmc:
      default:
        break;
    }
  }

  // The five-phase x-y voltages (replace the six-phase x-y PI's ux, uy); counted in the x-y stage.
  void five_step(Amp ialpha, Amp ibeta, Amp ix, Amp iy, Volt valpha, Volt vbeta, Speed omega, const SinCosQ30& sca,
                 bool enable, Volt& ux, Volt& uy) {
    five_.voltages(ialpha, ibeta, ix, iy, valpha, vbeta, omega, sca, ux, uy, n_.xy);
    if (!enable) ux = uy = Volt::zero();
  }

  DriveConfig<float> cfg_{};
  FixedDriveCounters n_{};
  FixedMotor m_{};
  Amp2 imax2_{};
  Fixed<30> vlim_k_{};
  Volt xy_max_{}, xy_min_{};  // -xy_max_ (configure: counted there if it saturates)
  FoldedGain<24, 4> xy_kp_{};  // Q24; its products round by 28 bits (32 folded)
  Fixed<31> xy_ki_tf_{};
  Fixed<46> half_tf_{};
  Fixed<30> delay_a_{};  // 1 - tf R/L
  Fixed<34> delay_b_{};  // tf/L
  Fixed<34> delay_c_{};  // tf p psi/L
  FoldedGain<40, 2> tf_p_{};  // tf p, Q40; its product rounds by 30 bits (32 folded)
  Fixed<45> ahead_turns_{};
  std::uint32_t pole_pairs_ = 4;
  PlainSums plain_{};
  FixedFlowToSpeed map_{};
  FixedFlowReference ref_{};
  FixedReferenceWindow window_{};
  FixedSpeedObserver observer_{};
  FixedFieldWeakening fw_{};
  FixedPasmc pasmc_{};
  FixedSmc smc_{};
  FixedCascadedPi pi_{};
  Volt xy_int_x_{}, xy_int_y_{};
  FixedFivePhaseXy five_{};
  int open_phase_ = -1;  // -1: six phases
  Volt u_prev_d_{}, u_prev_q_{};
  Amp id_ref_{};
  std::int64_t u_demand_sum_ = 0;  // raw Q20 sum over the slow period
  std::int64_t iq_sum_ = 0;        // raw Q24 sum
  std::uint32_t tick_in_period_ = 0;  // steps since the last slow tick
  FixedDriveTelemetry tel_{};
};

}  // namespace fuelpump::core::fixed
