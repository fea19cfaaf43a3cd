#pragma once
// Batch replay: per-step inverter inputs from a CSV file, plant states per step
// to a CSV file. Used by the fuelpump-plant executable; see plant_emulator/README.md.
//
// Input (header row required, exactly one of):
//   t_s,d_a1,d_b1,d_c1,d_a2,d_b2,d_c2   duties in [0, 1] (clamped), inverter enabled
//   t_s,ud_V,uq_V,ux_V,uy_V             voltages applied directly, bypassing the
//                                        inverter and its Vdc/sqrt(3) limit
// Row n must have t_s = t_first + n / f_pwm within kReplayTimeTolerance / f_pwm.
// Output: header, then one row for the initial state at t_first, then one row per
// input row with the state at the end of that row's PWM period (N + 1 data rows):
//   t_s,id_A,iq_A,ix_A,iy_A,omega_rad_s,theta_m_rad,flow_m3_s,Po_Pa,TL_Nm,flowmeter_m3_s
// flow_m3_s is the delivered flow Qout (Eq.(10)); omega/theta are mechanical.
// Numbers are written with %.17g (they round-trip through strtod).
#include <optional>
#include <stdexcept>
#include <string>

#include "fuelpump/plant/params.hpp"

namespace fuelpump::plant {

// Allowed deviation of t_s from t_first + n T_pwm, as a fraction of T_pwm
// (1 % = 0.5 us at 20 kHz): catches a missing or repeated row, accepts %.9g time stamps.
inline constexpr double kReplayTimeTolerance = 0.01;

// Bad input (CSV or parameters): the message starts with "<file>:<line>: ".
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ReplayOptions {
  std::string in_path;
  std::string out_path;
  PlantParams params{};
  std::optional<double> start_flow_m3_s;  // reset_steady(flow); empty = reset_standstill()
};

struct ReplayResult {
  std::size_t rows = 0;
  std::size_t duty_clamps = 0;
};

// Throws InputError for bad input, std::runtime_error for I/O failures.
ReplayResult run_replay(const ReplayOptions& opt);

}  // namespace fuelpump::plant
