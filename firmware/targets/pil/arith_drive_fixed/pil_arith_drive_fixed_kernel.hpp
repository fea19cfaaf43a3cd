#pragma once
// The application's fixed-point drive path (fuelpump/app/arith_drive.hpp,
// ArithDrive::step_fixed: what FirmwareApp runs with Arith::kFixed) as a PIL kernel:
// one record per current-loop step, the sample and the command as the float32 fields
// the SensorFrame and FuelCommand carry, the duties out as the float32 fields of the
// PwmCommand. The float fields go through the integer float boundary
// (core/fixed_float_bits.hpp), so the step is integer only from the record in to the
// record out (INTEGER_STEP: no soft-float call on the Cortex-M3, no float instruction
// on the M4F). Controller fixed at build time (FUELPUMP_PIL_CONTROLLER: 0 pi, 1 smc,
// 2 pasmc); gains the checked-in default design, as fuelpump-sim --arith fixed.
#include <cstdint>

#include "fuelpump/pil/drive_flags.hpp"

namespace fuelpump::pil::arith_drive_fixed {

struct ArithDriveInput {
  float i_phase_A[6];
  float theta_m_rad;
  float vdc_V;
  float flowmeter_m3_s;
  float flow_at_horizon_m3_s;  // the engine controller's demand at t + l_y
  float start_flow_m3_s;       // read on the first record only (steady start)
  std::uint32_t enable;
};
static_assert(sizeof(ArithDriveInput) == 48, "record layout is part of the trace format");

// flags: fuelpump/pil/drive_flags.hpp

// Python struct "<7fI"; flags is field 7.
struct ArithDriveOutput {
  float duty[6];
  float omega_est_rad_s;  // what ArithDrive::omega_rad_s() gives (the application's overspeed input)
  std::uint32_t flags;
};
static_assert(sizeof(ArithDriveOutput) == 32, "record layout is part of the trace format");

}  // namespace fuelpump::pil::arith_drive_fixed
