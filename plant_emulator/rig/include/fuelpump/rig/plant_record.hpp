#pragma once
// The plant's side of a trace row: what the plant emulator knows at one PWM
// period. One definition for the in-process loop (tools/sim), the plant process
// of the HIL rig (its plant.csv log) and the HIL report that reads that log.
// CSV with %.17g, which round-trips a double.
#include <cstdio>
#include <string>
#include <vector>

#include "fuelpump/plant/plant.hpp"

namespace fuelpump::rig {

struct PlantRecord {
  double t_s, flowmeter_m3_s, flow_m3_s, omega_rad_s, id_A, iq_A, ix_A, iy_A, Po_Pa, TL_Nm, Te_Nm;
};
inline constexpr std::size_t kPlantRecordFields = 11;

inline PlantRecord plant_record(const plant::Plant& p) {
  const plant::PlantOutputs o = p.outputs();
  const plant::PlantState& s = p.state();
  return {s.t_s, s.flowmeter_m3_s, o.Qout_m3_s, s.omega_m_rad_s, s.id_A, s.iq_A, s.ix_A, s.iy_A,
          o.Po_Pa, o.TL_Nm, o.Te_Nm};
}

// The record from the numbers of one log line (after the leading k).
inline PlantRecord plant_record_from(const double* v) {
  return {v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8], v[9], v[10]};
}

// plant.csv: k, then the fields above in order.
inline constexpr const char* kPlantLogHeader = "k,t_s,flowmeter_m3_s,flow_m3_s,omega_rad_s,id_A,iq_A,ix_A,iy_A,Po_Pa,TL_Nm,Te_Nm";

inline bool write_plant_log(const std::string& path, const std::vector<PlantRecord>& rows) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) return false;
  std::fprintf(f, "%s\n", kPlantLogHeader);
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const PlantRecord& r = rows[k];
    std::fprintf(f, "%zu,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", k, r.t_s,
                 r.flowmeter_m3_s, r.flow_m3_s, r.omega_rad_s, r.id_A, r.iq_A, r.ix_A, r.iy_A, r.Po_Pa, r.TL_Nm,
                 r.Te_Nm);
  }
  return std::fclose(f) == 0;
}

}  // namespace fuelpump::rig
