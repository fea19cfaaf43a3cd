#pragma once
// Reports of a periodic run: one JSON object with every figure and the
// conditions it was taken under, and the histogram bins as CSV for plotting.
// Written after the loop, never from it.
#include <cstdint>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "fuelpump/rt/options.hpp"
#include "fuelpump/rt/periodic.hpp"
#include "fuelpump/rt/rt_thread.hpp"
#include "fuelpump/rt/system_info.hpp"

namespace fuelpump::rt {

struct ReportContext {
  std::string tool;                 // e.g. "fuelpump-rtloop"
  SystemInfo system;
  RtSetupResult thread;
  PeriodicConfig periodic;
  std::uint64_t events_dropped = 0; // the event ring's overflow count
  // Extra fields of the caller, as "key" -> JSON value text (already quoted if a string).
  std::vector<std::pair<std::string, std::string>> app;
};

void write_json_report(std::ostream& os, const ReportContext& ctx, const LoopStats& stats);

// Columns: histogram,lower_us,upper_us,count (every bin of every histogram;
// the underflow bin's lower edge is 0, the overflow bin's upper edge is "inf").
void write_histogram_csv(std::ostream& os, const LoopStats& stats);

// JSON string literal of s (quotes and escapes).
std::string json_string(const std::string& s);

}  // namespace fuelpump::rt
