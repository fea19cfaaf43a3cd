#pragma once
// The control core's Drive<float> as a PIL kernel: one record per current-loop
// step. The controller is fixed at build time (FUELPUMP_PIL_CONTROLLER: 0 pi,
// 1 smc, 2 pasmc); gains are the checked-in default design, the rest the
// defaults of DriveConfig, i.e. exactly what fuelpump-sim runs.
#include <cstdint>

#include "fuelpump/pil/drive_flags.hpp"

namespace fuelpump::pil::drive {

struct DriveInput {
  float i_phase_A[6];
  float theta_m_rad;
  float vdc_V;
  float flowmeter_m3_s;
  float flow_at_horizon_m3_s;   // the engine controller's demand at t + l_y
  float start_flow_m3_s;        // read on the first record only (steady start)
  std::uint32_t enable;
};
static_assert(sizeof(DriveInput) == 48, "record layout is part of the trace format");

// flags: fuelpump/pil/drive_flags.hpp

struct DriveOutput {
  float duty[6];
  float ud_V, uq_V;
  float u_demand_V;
  float id_ref_A;
  float omega_est_rad_s;
  float accel_est_rad_s2;
  std::uint32_t flags;
};
static_assert(sizeof(DriveOutput) == 52, "record layout is part of the trace format");

}  // namespace fuelpump::pil::drive
