#pragma once
// The firmware's per-step log of fuelpump-fw --step-log: what the drive knew at
// each step, for tools/hil's report (tools/hil_rig/hil_report.cpp reads it).
// CSV, one row per drive step; floats as %.9g (written by std::to_chars), which round-trips float32.
// Columns: sensor_counter, then the fields of StepRecord (fuelpump/app/step_record.hpp) in order.
//
// StepLogWriter streams it: each row is formatted as the step runs into a fixed
// stdio buffer (hal::RowLogWriter) that goes to the file when full, so memory does
// not grow with the run. write_step_log writes rows kept in memory (the FIL
// bridge) through the same row formatter: the same bytes either way.
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "fuelpump/app/step_record.hpp"
#include "fuelpump/hal/row_log_writer.hpp"

namespace fuelpump::fw {

// One row (with its newline); false on a write error. std::to_chars with precision 9
// writes the bytes %.9g writes (C++17 [charconv]: as printf would), at a fraction of
// printf's cost: the row is formatted in the firmware's step, on the lockstep round trip.
inline bool write_step_row(std::FILE* f, const StepRecord& r) {
  const float v[] = {r.omega_est_rad_s, r.omega_ref_rad_s, r.id_ref_A, r.ud_V, r.uq_V, r.u_demand_V, r.u_limit_V};
  const float w[] = {r.ym_omega_rad_s, r.s2, r.eps2, r.gam2};
  constexpr std::size_t kFloats = sizeof v / sizeof v[0] + sizeof w / sizeof w[0] + sizeof r.duty / sizeof r.duty[0];
  char line[2 * 12 + kFloats * 24];  // a float at %.9g is at most 16 characters
  char* p = line;
  char* const end = line + sizeof line - 1;  // room for the newline
  auto put = [&](float x) {
    *p++ = ',';
    p = std::to_chars(p, end, static_cast<double>(x), std::chars_format::general, 9).ptr;
  };
  p = std::to_chars(p, end, r.sensor_counter).ptr;
  for (const float x : v) put(x);
  *p++ = ',';
  p = std::to_chars(p, end, static_cast<unsigned>(r.voltage_limited)).ptr;
  for (const float x : w) put(x);
  for (const float d : r.duty) put(d);
  *p++ = '\n';
  const auto n = static_cast<std::size_t>(p - line);
  return std::fwrite(line, 1, n, f) == n;
}

// The streamed step log (hal::RowLogWriter: a fixed 1 MiB buffer, about 5000 rows
// between two write(2) calls).
using StepLogWriter = hal::RowLogWriter<StepRecord>;
// Opens path and writes the header; nullptr (and *error) when it cannot.
inline std::unique_ptr<StepLogWriter> open_step_log(const std::string& path, std::string* error) {
  return StepLogWriter::open(
      path, kStepLogHeader, [](std::FILE* f, std::uint64_t, const StepRecord& r) { return write_step_row(f, r); },
      error);
}

inline bool write_step_log(const std::string& path, const std::vector<StepRecord>& rows) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) return false;
  bool ok = std::fprintf(f, "%s\n", kStepLogHeader) > 0;
  for (const StepRecord& r : rows) ok = write_step_row(f, r) && ok;
  return std::fclose(f) == 0 && ok;
}

}  // namespace fuelpump::fw
