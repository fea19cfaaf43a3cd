#pragma once
// The application's drive (fuelpump/app/arith_drive.hpp, ArithDrive) through an open
// phase, as a PIL kernel: one record per current-loop step, the sample and the command
// as the float32 fields the frames carry, plus the phase the application's fault
// monitor has found open (-1: none). When that changes the step calls
// ArithDrive::set_open_phase first, as FirmwareApp's fault hook does before the drive
// step of the same period, so the five-phase path (core/five_phase.hpp,
// core/fixed_five_phase.hpp) runs on the MCU. Arithmetic fixed at build time
// (FUELPUMP_PIL_ARITH_FIXED: 0 float, 1 fixed, then the step is integer only from the
// record in to the record out, INTEGER_STEP); controller FUELPUMP_PIL_CONTROLLER (0 pi,
// 1 smc, 2 pasmc); gains the checked-in default design, as fuelpump-sim runs them.
#include <cstdint>

#include "fuelpump/pil/drive_flags.hpp"

namespace fuelpump::pil::open_phase {

struct OpenPhaseInput {
  float i_phase_A[6];
  float theta_m_rad;
  float vdc_V;
  float flowmeter_m3_s;
  float flow_at_horizon_m3_s;  // the engine controller's demand at t + l_y
  float start_flow_m3_s;       // read on the first record only (steady start)
  std::uint32_t enable;
  std::int32_t open_phase;     // 0..5 (a1 b1 c1 a2 b2 c2) or -1: six phases
};
static_assert(sizeof(OpenPhaseInput) == 52, "record layout is part of the trace format");

// flags: fuelpump/pil/drive_flags.hpp

// Python struct "<7fiI"; flags is field 8.
struct OpenPhaseOutput {
  float duty[6];
  float omega_est_rad_s;   // the drive's speed estimate
  std::int32_t open_phase;  // the drive's mode after the step (ArithDrive::open_phase())
  std::uint32_t flags;
};
static_assert(sizeof(OpenPhaseOutput) == 36, "record layout is part of the trace format");

}  // namespace fuelpump::pil::open_phase
