#pragma once
// The firmware's per-step log of fuelpump-fw --step-log: what the drive knew at
// each step, for tools/hil's report (tools/hil_rig/hil_report.cpp reads it).
// CSV, one row per drive step; floats as %.9g, which round-trips float32.
// Columns: sensor_counter, then the fields of StepRecord (fuelpump/app/step_record.hpp) in order.
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "fuelpump/app/step_record.hpp"

namespace fuelpump::fw {

inline bool write_step_log(const std::string& path, const std::vector<StepRecord>& rows) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) return false;
  std::fprintf(f, "%s\n", kStepLogHeader);
  for (const StepRecord& r : rows) {
    std::fprintf(f, "%u,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%u,%.9g,%.9g,%.9g,%.9g", r.sensor_counter,
                 static_cast<double>(r.omega_est_rad_s), static_cast<double>(r.omega_ref_rad_s),
                 static_cast<double>(r.id_ref_A), static_cast<double>(r.ud_V), static_cast<double>(r.uq_V),
                 static_cast<double>(r.u_demand_V), static_cast<double>(r.u_limit_V), r.voltage_limited,
                 static_cast<double>(r.ym_omega_rad_s), static_cast<double>(r.s2), static_cast<double>(r.eps2),
                 static_cast<double>(r.gam2));
    for (float d : r.duty) std::fprintf(f, ",%.9g", static_cast<double>(d));
    std::fprintf(f, "\n");
  }
  return std::fclose(f) == 0;
}

}  // namespace fuelpump::fw
