#pragma once
// The firmware's per-step log of fuelpump-fw --step-log: what the drive knew at
// each step, for tools/hil's report (tools/hil_rig/hil_report.cpp reads it).
// CSV, one row per drive step; floats as %.9g, which round-trips float32.
// Columns: sensor_counter, then the fields of StepRecord in order.
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "fuelpump/app/hil_io_link.hpp"

namespace fuelpump::fw {

struct StepRecord {
  std::uint32_t sensor_counter;
  float omega_est_rad_s, omega_ref_rad_s, id_ref_A, ud_V, uq_V, u_demand_V, u_limit_V;
  std::uint32_t voltage_limited;
  float ym_omega_rad_s, s2, eps2, gam2;
  float duty[6];
};

inline constexpr const char* kStepLogHeader =
    "sensor_counter,omega_est_rad_s,omega_ref_rad_s,id_ref_A,ud_V,uq_V,u_demand_V,u_limit_V,voltage_limited,"
    "ym_omega_rad_s,s2,eps2,gam2,d_a1,d_b1,d_c1,d_a2,d_b2,d_c2";

inline StepRecord step_record(const app::HilIoLink& link) {
  const app::FirmwareApp& a = link.app();
  const core::Drive<float>& d = a.drive();
  const core::DriveTelemetry<float>& t = d.telemetry();
  StepRecord r{};
  r.sensor_counter = link.last_sensor_counter();
  r.omega_est_rad_s = t.omega_rad_s;
  r.omega_ref_rad_s = t.omega_ref_rad_s;
  r.id_ref_A = t.id_ref_A;
  r.ud_V = t.ud_V;
  r.uq_V = t.uq_V;
  r.u_demand_V = t.u_demand_V;
  r.u_limit_V = t.u_limit_V;
  r.voltage_limited = t.voltage_limited ? 1U : 0U;
  if (d.config().controller == core::ControllerKind::kPasmc) {
    const core::PasmcTelemetry<float> p = d.pasmc_telemetry();
    r.ym_omega_rad_s = p.ym_omega_rad_s;
    r.s2 = p.s2;
    r.eps2 = p.eps2;
    r.gam2 = p.gam2;
  }
  for (int i = 0; i < 6; ++i) r.duty[i] = a.last_output().duty[i];
  return r;
}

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
