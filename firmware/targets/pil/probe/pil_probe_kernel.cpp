#include "pil_probe_kernel.hpp"

#include <cstdint>

#include "fuelpump/pil/kernel.hpp"

namespace fuelpump::pil::probe {

SinCos sin_cos(float x_rad) {
  constexpr float kTwoOverPi = 0.636619772f;
  // pi/2 = kHalfPiHi + kHalfPiLo; kHalfPiHi has 8 significant bits, so q * kHalfPiHi is
  // exact for |q| < 2^16.
  constexpr float kHalfPiHi = 1.5703125f;
  constexpr float kHalfPiLo = 4.83826794897e-4f;
  const float quadrant_f = x_rad * kTwoOverPi;
  const std::int32_t quadrant =
      static_cast<std::int32_t>(quadrant_f + (quadrant_f >= 0.0f ? 0.5f : -0.5f));
  const float q = static_cast<float>(quadrant);
  const float r = (x_rad - q * kHalfPiHi) - q * kHalfPiLo;  // |r| <= pi/4 (+ rounding)
  const float r2 = r * r;
  // Taylor coefficients (-1)^k / n!, Horner form.
  const float s =
      r + r * r2 *
              (-1.66666667e-1f +
               r2 * (8.33333333e-3f +
                     r2 * (-1.98412698e-4f + r2 * (2.75573192e-6f + r2 * -2.50521084e-8f))));
  const float c =
      1.0f +
      r2 * (-0.5f +
            r2 * (4.16666667e-2f +
                  r2 * (-1.38888889e-3f + r2 * (2.48015873e-5f + r2 * -2.75573192e-7f))));
  switch (quadrant & 3) {
    case 0:
      return {s, c};
    case 1:
      return {c, -s};
    case 2:
      return {-s, -c};
    default:
      return {-c, s};
  }
}

namespace {

struct PiGains {
  float kp_V_per_A;
  float ki_V_per_A_s;
};

class ProbeKernel final : public TypedPilKernel<ProbeKernel, ProbeInput, ProbeOutput> {
 public:
  void reset() override {
    integral_d_V_ = 0.0f;
    integral_q_V_ = 0.0f;
  }

  void step_typed(const ProbeInput& in, ProbeOutput& out) {
    const SinCos sc = sin_cos(in.theta_e_rad);
    // Park transform.
    const float id_A = in.i_alpha_A * sc.cos + in.i_beta_A * sc.sin;
    const float iq_A = -in.i_alpha_A * sc.sin + in.i_beta_A * sc.cos;
    // PI, integral first (forward Euler), then the unlimited command.
    const float error_d_A = in.id_ref_A - id_A;
    const float error_q_A = in.iq_ref_A - iq_A;
    integral_d_V_ += kKiTs_V_per_A * error_d_A;
    integral_q_V_ += kKiTs_V_per_A * error_q_A;
    float vd_V = kGains.kp_V_per_A * error_d_A + integral_d_V_;
    float vq_V = kGains.kp_V_per_A * error_q_A + integral_q_V_;
    // Voltage circle of the space-vector modulator: |v| <= bus_V / sqrt(3).
    const float v_max_V = in.bus_V * kInvSqrt3;
    const float v_norm_V = __builtin_sqrtf(vd_V * vd_V + vq_V * vq_V);
    std::uint32_t saturated = 0u;
    if (v_norm_V > v_max_V) {
      const float scale = v_max_V / v_norm_V;
      vd_V *= scale;
      vq_V *= scale;
      // Anti-windup: the integral takes what the limited command leaves.
      integral_d_V_ = vd_V - kGains.kp_V_per_A * error_d_A;
      integral_q_V_ = vq_V - kGains.kp_V_per_A * error_q_A;
      saturated = 1u;
    }
    out.id_A = id_A;
    out.iq_A = iq_A;
    out.vd_V = vd_V;
    out.vq_V = vq_V;
    out.v_alpha_V = vd_V * sc.cos - vq_V * sc.sin;  // inverse Park
    out.v_beta_V = vd_V * sc.sin + vq_V * sc.cos;
    out.saturated = saturated;
  }

 private:
  static constexpr float kSamplePeriod_s = 50e-6f;  // 20 kHz current loop
  static constexpr PiGains kGains{2.0f, 400.0f};
  static constexpr float kKiTs_V_per_A = kGains.ki_V_per_A_s * kSamplePeriod_s;
  static constexpr float kInvSqrt3 = 0.577350269f;

  float integral_d_V_ = 0.0f;
  float integral_q_V_ = 0.0f;
};

ProbeKernel g_probe_kernel;

}  // namespace
}  // namespace fuelpump::pil::probe

fuelpump::pil::PilKernel& fuelpump::pil::pil_kernel() {
  return fuelpump::pil::probe::g_probe_kernel;
}
