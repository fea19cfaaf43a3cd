#pragma once
// Probe kernel of the PIL harness: a small current loop with the shape of the real one
// (Park transform, two PI regulators, voltage-circle limit with anti-windup, inverse
// Park), float32 only, its own sin/cos (no libm). It exists to test the harness end to
// end; the real controllers plug into the same interface (fuelpump/pil/kernel.hpp).
#include <cstdint>

namespace fuelpump::pil::probe {

struct ProbeInput {
  float i_alpha_A;
  float i_beta_A;
  float theta_e_rad;  // electrical angle, any value (range-reduced inside)
  float id_ref_A;
  float iq_ref_A;
  float bus_V;
};
static_assert(sizeof(ProbeInput) == 24, "record layout is part of the trace format");

struct ProbeOutput {
  float id_A;
  float iq_A;
  float vd_V;
  float vq_V;
  float v_alpha_V;
  float v_beta_V;
  std::uint32_t saturated;  // 1 when the voltage circle limited the command
};
static_assert(sizeof(ProbeOutput) == 28, "record layout is part of the trace format");

// python struct format of ProbeOutput, for tools/pil/pil_compare.
inline constexpr char kProbeOutputFormat[] = "<6fI";

struct SinCos {
  float sin;
  float cos;
};

// sin and cos of x in float32: quadrant reduction by pi/2 (Cody-Waite, two constants),
// then Taylor polynomials on [-pi/4, pi/4] (degree 11 and 10). Largest absolute error
// against double-precision libm: 8.3e-8 for |x| < 200 rad (step 1e-4). Valid for
// |x| < 2^16 * pi/2.
SinCos sin_cos(float x_rad);

}  // namespace fuelpump::pil::probe
