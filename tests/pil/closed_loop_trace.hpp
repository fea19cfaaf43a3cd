#pragma once
// What the closed-loop trace generators of tests/pil share (drive, drive_fixed,
// arith_drive_fixed, open_phase, app): main's frame (the arguments, the exception
// report), the PIL scenario run for a given number of periods, the float sample and
// command of a period copied into a record as the frames carry them, and the trace
// file with its end check (exactly one record per step).
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <stdexcept>

#include "closed_loop.hpp"
#include "fuelpump/pil/host_trace_io.hpp"

namespace fuelpump::pil::trace {

inline constexpr double kPwmPeriod_s = 50e-6;  // the drive's 20 kHz

// tools/scenarios/pil_trace.toml, its duration set so that the closed loop runs `steps`
// periods of period_s (run rows = steps).
inline sim::Scenario pil_scenario(std::uint64_t steps, double period_s = kPwmPeriod_s) {
  sim::Scenario sc = sim::load_scenario(sim::scenario_dir() + "/pil_trace.toml");
  sc.duration_s = static_cast<double>(steps - 1) * period_s;
  return sc;
}

// The sample's float fields into a record that has them (i_phase_A, theta_m_rad, vdc_V,
// flowmeter_m3_s), as the SensorFrame carries them.
template <typename Record, typename Sample>
void set_float_sample(Record& r, const Sample& s) {
  static_assert(sizeof r.i_phase_A == sizeof s.i_phase_A, "six float phase currents");
  std::memcpy(r.i_phase_A, s.i_phase_A, sizeof r.i_phase_A);
  r.theta_m_rad = s.theta_m_rad;
  r.vdc_V = s.vdc_V;
  r.flowmeter_m3_s = s.flowmeter_m3_s;
}

// The sample, the period's command and the scenario's start flow (read on the first
// record only) into a drive record (DriveInput's float fields).
template <typename Record, typename Sample, typename Command>
void set_float_period(Record& r, const Sample& s, const Command& cmd, const sim::Scenario& sc) {
  set_float_sample(r, s);
  r.flow_at_horizon_m3_s = cmd.flow_at_horizon_m3_s;
  r.start_flow_m3_s = static_cast<float>(sc.start_flow_m3_s);
  r.enable = cmd.enable ? 1U : 0U;
}

// The input trace of `steps` records. append() counts every period (a record past
// `steps` is counted, not written); finish() is true when exactly `steps` went out and
// the file is complete, and says on stderr otherwise.
template <typename Record>
class ClosedLoopTrace {
 public:
  ClosedLoopTrace(const char* path, std::uint64_t steps) : writer_(path, steps), steps_(steps) {}
  void append(const Record& r) {
    if (written_ < steps_ && !writer_.append(r)) throw std::runtime_error("cannot write the trace");
    ++written_;
  }
  std::uint64_t written() const { return written_; }
  bool finish(const char* program) {
    if (written_ == steps_ && writer_.finish()) return true;
    std::fprintf(stderr, "%s: %llu records for %llu steps\n", program, static_cast<unsigned long long>(written_),
                 static_cast<unsigned long long>(steps_));
    return false;
  }

 private:
  InputTraceWriter<Record> writer_;
  std::uint64_t steps_;
  std::uint64_t written_ = 0;
};

// main's frame: `<trace file> <steps>` (exit 2 on a bad argument), then
// body(trace_path, steps) -> exit status; an exception is reported and exits 1.
template <typename Body>
int generator_main(int argc, char** argv, Body&& body) {
  const char* trace_path = nullptr;
  std::uint64_t steps = 0;
  if (!parse_generator_args(argc, argv, trace_path, steps)) return 2;
  try {
    return body(trace_path, steps);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", argv[0], e.what());
    return 1;
  }
}

}  // namespace fuelpump::pil::trace
