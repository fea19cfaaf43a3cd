#pragma once
// The plant's side of a trace row: what the plant emulator knows at one PWM
// period. One definition for the in-process loop (tools/sim), the plant process
// of the HIL rig (its plant.csv log) and the HIL report that reads that log.
// CSV with %.17g (written by std::to_chars), which round-trips a double.
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "fuelpump/hal/row_log_writer.hpp"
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

// One row of plant.csv (with its newline); false on a write error. std::to_chars with
// precision 17 writes the bytes %.17g writes (C++17 [charconv]: as printf would), at a
// fraction of printf's cost: the row is formatted in the plant's period, on the
// lockstep round trip.
inline bool write_plant_row(std::FILE* f, std::uint64_t k, const PlantRecord& r) {
  char line[24 + kPlantRecordFields * 32];  // a double is at most 24 characters here
  char* p = line;
  char* const end = line + sizeof line - 1;  // room for the newline
  p = std::to_chars(p, end, k).ptr;
  const double v[kPlantRecordFields] = {r.t_s, r.flowmeter_m3_s, r.flow_m3_s, r.omega_rad_s, r.id_A, r.iq_A,
                                        r.ix_A, r.iy_A, r.Po_Pa, r.TL_Nm, r.Te_Nm};
  for (const double x : v) {
    *p++ = ',';
    p = std::to_chars(p, end, x, std::chars_format::general, 17).ptr;
  }
  *p++ = '\n';
  const auto n = static_cast<std::size_t>(p - line);
  return std::fwrite(line, 1, n, f) == n;
}

inline bool write_plant_log(const std::string& path, const std::vector<PlantRecord>& rows) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) return false;
  bool ok = std::fprintf(f, "%s\n", kPlantLogHeader) > 0;
  for (std::size_t k = 0; k < rows.size(); ++k) ok = write_plant_row(f, k, rows[k]) && ok;
  return std::fclose(f) == 0 && ok;
}

// plant.csv streamed (hal::RowLogWriter: a fixed buffer, memory flat over the run);
// the same bytes as write_plant_log.
using PlantLogWriter = hal::RowLogWriter<PlantRecord>;
// Opens path and writes the header; nullptr when it cannot be opened.
inline std::unique_ptr<PlantLogWriter> open_plant_log(const std::string& path) {
  return PlantLogWriter::open(path, kPlantLogHeader, write_plant_row);
}

}  // namespace fuelpump::rig
