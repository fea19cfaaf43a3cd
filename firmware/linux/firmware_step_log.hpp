#pragma once
// The firmware's per-step log of fuelpump-fw --step-log: what the drive knew at
// each step, for tools/hil's report (tools/hil_rig/hil_report.cpp reads it).
// CSV, one row per drive step; floats as %.9g (written by std::to_chars), which round-trips float32.
// Columns: sensor_counter, then the fields of StepRecord (fuelpump/app/step_record.hpp) in order.
//
// StepLogWriter streams it: each row is formatted as the step runs into a fixed
// stdio buffer (kStepLogBuffer) that goes to the file when full, so memory does
// not grow with the run. write_step_log writes rows kept in memory (the FIL
// bridge) through the same row formatter: the same bytes either way.
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "fuelpump/app/step_record.hpp"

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

// 1 MiB: about 5000 rows between two write(2) calls.
inline constexpr std::size_t kStepLogBuffer = std::size_t{1} << 20;

class StepLogWriter {
 public:
  // Opens path and writes the header; nullptr (and *error) when it cannot.
  static std::unique_ptr<StepLogWriter> open(const std::string& path, std::string* error) {
    std::FILE* f = std::fopen(path.c_str(), "w");
    if (f == nullptr) {
      if (error != nullptr) *error = "cannot write " + path;
      return nullptr;
    }
    std::unique_ptr<StepLogWriter> w(new StepLogWriter(f));
    if (std::setvbuf(f, w->buffer_.get(), _IOFBF, kStepLogBuffer) != 0 || std::fprintf(f, "%s\n", kStepLogHeader) < 0) {
      w->ok_ = false;
    }
    return w;
  }
  ~StepLogWriter() { (void)close(); }
  StepLogWriter(const StepLogWriter&) = delete;
  StepLogWriter& operator=(const StepLogWriter&) = delete;

  void write(const StepRecord& r) {
    if (f_ == nullptr) return;
    ok_ = write_step_row(f_, r) && ok_;
    ++rows_;
  }
  // Writes what is buffered and closes; false if any write failed.
  bool close() {
    if (f_ != nullptr) {
      ok_ = std::fclose(f_) == 0 && ok_;
      f_ = nullptr;
    }
    return ok_;
  }
  std::uint64_t rows() const { return rows_; }

 private:
  explicit StepLogWriter(std::FILE* f) : f_(f), buffer_(new char[kStepLogBuffer]()) {}
  std::FILE* f_;
  std::unique_ptr<char[]> buffer_;  // zeroed (touched once: flat RSS); outlives f_: close() runs before it is freed
  bool ok_ = true;
  std::uint64_t rows_ = 0;
};

inline bool write_step_log(const std::string& path, const std::vector<StepRecord>& rows) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) return false;
  bool ok = std::fprintf(f, "%s\n", kStepLogHeader) > 0;
  for (const StepRecord& r : rows) ok = write_step_row(f, r) && ok;
  return std::fclose(f) == 0 && ok;
}

}  // namespace fuelpump::fw
