#pragma once
// RecordingBus: every frame the firmware process sends and receives, kept in
// memory (preallocated) and written as candump -l at exit: no file I/O on the
// fast path. Frames beyond the capacity are counted, never silently lost.
//
// Received frames carry their arrival stamp but are kept in processing order,
// so a telemetry burst sent after a frame that arrived earlier would step back
// in time; write() puts them in time order, as candump -l would have logged
// them (a stable sort: frames with equal stamps keep their order).
#include <algorithm>
#include <cstdint>
#include <vector>

#include "fuelpump/hal/bus.hpp"
#include "fuelpump/hal/bus_options.hpp"
#include "fuelpump/hal/candump_log.hpp"

namespace fuelpump::fw {

class RecordingBus final : public fuelpump::hal::Bus {
 public:
  RecordingBus(fuelpump::hal::Bus& inner, std::size_t capacity) : inner_(inner) { rec_.reserve(capacity); }
  using Bus::receive;
  bool send(const fuelpump::hal::CanFrame& f) override {
    keep(f, fuelpump::hal::realtime_ns());
    return inner_.send(f);
  }
  int receive(fuelpump::hal::CanFrame* out, int max, int timeout_us, std::int64_t* stamps_ns) override {
    std::int64_t local[64];
    std::int64_t* stamps = stamps_ns != nullptr ? stamps_ns : local;
    const int n = inner_.receive(out, stamps_ns != nullptr ? max : (max > 64 ? 64 : max), timeout_us, stamps);
    // a transport without a stamp (0) gets the time it was read: never the time of writing
    for (int i = 0; i < n; ++i) keep(out[i], stamps[i] != 0 ? stamps[i] : fuelpump::hal::realtime_ns());
    return n;
  }
  const char* name() const override { return inner_.name(); }
  const char* last_error() const override { return inner_.last_error(); }
  fuelpump::hal::BusStats stats() const override { return inner_.stats(); }
  // Sorts the record by time stamp (once, at exit) and writes it.
  bool write(fuelpump::hal::CandumpWriter& w) {
    std::stable_sort(rec_.begin(), rec_.end(), [](const Rec& a, const Rec& b) { return a.stamp_ns < b.stamp_ns; });
    bool ok = true;
    for (const Rec& r : rec_) ok = w.write(r.frame, r.stamp_ns) && ok;
    return w.flush() && ok;
  }
  std::uint64_t dropped() const { return dropped_; }

 private:
  struct Rec {
    fuelpump::hal::CanFrame frame;
    std::int64_t stamp_ns;
  };
  void keep(const fuelpump::hal::CanFrame& f, std::int64_t stamp_ns) {
    if (rec_.size() < rec_.capacity()) {
      rec_.push_back({f, stamp_ns});
    } else {
      ++dropped_;
    }
  }
  fuelpump::hal::Bus& inner_;
  std::vector<Rec> rec_;
  std::uint64_t dropped_ = 0;
};

}  // namespace fuelpump::fw
