// Input trace of the probe kernel, recorded from a closed loop on the host: the host
// build of the kernel drives a small PMSM model (dq frame), and every step's kernel
// input is written to the trace. The PIL test then replays the trace on the host and on
// the target; this is the workflow the real controllers follow with the plant emulator.
//
// Scenario: electrical speed ramps to 500 Hz and back, the current references step
// every 5000 samples, the bus sags to 9 V between 30 % and 40 % of the run (the voltage
// limiter saturates), and one stretch carries an angle far outside [-pi, pi) (the
// range reduction of sin_cos). Deterministic: the same trace on every machine.
//
//   pil_trace_probe <trace file> <steps>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "fuelpump/pil/host_trace_io.hpp"
#include "fuelpump/pil/kernel.hpp"
#include "pil_probe_kernel.hpp"

namespace {

using fuelpump::pil::probe::ProbeInput;
using fuelpump::pil::probe::ProbeOutput;

constexpr double kPi = 3.14159265358979323846;
constexpr double kSamplePeriod_s = 50e-6;  // the probe's 20 kHz
constexpr int kPlantSubsteps = 10;

// Surface PMSM, electrical quantities, dq frame aligned with the rotor flux.
struct Pmsm {
  static constexpr double kResistance_Ohm = 0.2;
  static constexpr double kInductance_H = 200e-6;
  static constexpr double kFluxLinkage_Wb = 0.003;
  double id_A = 0.0;
  double iq_A = 0.0;

  void advance(double vd_V, double vq_V, double omega_rad_s, double dt_s) {
    const double did = (vd_V - kResistance_Ohm * id_A + omega_rad_s * kInductance_H * iq_A) / kInductance_H;
    const double diq = (vq_V - kResistance_Ohm * iq_A - omega_rad_s * (kInductance_H * id_A + kFluxLinkage_Wb)) /
                       kInductance_H;
    id_A += did * dt_s;
    iq_A += diq * dt_s;
  }
};

// Deterministic noise, uniform in [-1, 1).
class Noise {
 public:
  double next() {
    state_ = state_ * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(state_ >> 11) * (2.0 / 9007199254740992.0) - 1.0;
  }

 private:
  std::uint64_t state_ = 0x5EEDu;
};

double iq_reference_A(std::uint64_t segment) {
  return (segment % 4u == 3u) ? -4.0 : 2.0 + static_cast<double>(segment % 4u) * 6.0;
}

}  // namespace

int main(int argc, char** argv) {
  const char* trace_path = nullptr;
  std::uint64_t steps = 0;
  if (!fuelpump::pil::parse_generator_args(argc, argv, trace_path, steps)) return 2;
  fuelpump::pil::InputTraceWriter<ProbeInput> trace(trace_path, steps);
  fuelpump::pil::PilKernel& kernel = fuelpump::pil::pil_kernel();
  kernel.reset();
  Pmsm motor;
  Noise noise;
  double theta_rad = 0.0;
  std::uint64_t saturated_steps = 0;
  for (std::uint64_t k = 0; k < steps; ++k) {
    const double phase = static_cast<double>(k) / static_cast<double>(steps);  // 0..1
    const double omega_rad_s = 2.0 * kPi * 500.0 * std::sin(kPi * phase);
    // Measurement: stator-frame currents with ADC noise, angle with a small error.
    const double theta_measured_rad = theta_rad + 0.01 * std::sin(2.0 * kPi * 7.0 * phase);
    const double c = std::cos(theta_rad);
    const double s = std::sin(theta_rad);
    const double i_alpha_A = motor.id_A * c - motor.iq_A * s + 0.05 * noise.next();
    const double i_beta_A = motor.id_A * s + motor.iq_A * c + 0.05 * noise.next();
    // An unwrapped angle for a while, as an integrator without wrap would give.
    const double theta_out_rad =
        (phase > 0.6 && phase < 0.65) ? theta_measured_rad + 2.0 * kPi * 40.0 : theta_measured_rad;
    const double bus_V = (phase > 0.3 && phase < 0.4) ? 9.0 : 28.0 + 0.5 * noise.next();
    const ProbeInput input{
        static_cast<float>(i_alpha_A),
        static_cast<float>(i_beta_A),
        static_cast<float>(theta_out_rad),
        static_cast<float>(((k / 20000u) % 2u == 1u) ? -3.0 : 0.0),
        static_cast<float>(iq_reference_A(k / 5000u)),
        static_cast<float>(bus_V),
    };
    if (!trace.append(input)) {
      std::fprintf(stderr, "%s: cannot write %s\n", argv[0], argv[1]);
      return 1;
    }
    ProbeOutput output{};
    kernel.step(&input, &output);
    saturated_steps += output.saturated;
    // The voltage acts for one period (zero-order hold), in the rotor frame.
    const double v_alpha_V = static_cast<double>(output.v_alpha_V);
    const double v_beta_V = static_cast<double>(output.v_beta_V);
    const double vd_V = v_alpha_V * c + v_beta_V * s;
    const double vq_V = -v_alpha_V * s + v_beta_V * c;
    for (int substep = 0; substep < kPlantSubsteps; ++substep) {
      motor.advance(vd_V, vq_V, omega_rad_s, kSamplePeriod_s / kPlantSubsteps);
    }
    theta_rad = std::fmod(theta_rad + omega_rad_s * kSamplePeriod_s + kPi, 2.0 * kPi) - kPi;
  }
  if (!trace.finish()) {
    std::fprintf(stderr, "%s: cannot write %s\n", argv[0], argv[1]);
    return 1;
  }
  std::printf("%s: %llu steps, voltage limit active in %llu\n", argv[1],
              static_cast<unsigned long long>(steps), static_cast<unsigned long long>(saturated_steps));
  return 0;
}
