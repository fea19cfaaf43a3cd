#pragma once
// candump -l / -L log format, for any transport:
//   (1700000000.123456) vcan0 200#0A1B2C3D4E5F6071       classic CAN
//   (1700000000.123456) vcan0 101##1<hex>                CAN FD (flags nibble)
//   (1700000000.123456) vcan0 12345678#0102              29-bit identifier
// The time stamp is seconds.microseconds (10 digits before the point, as candump
// prints them), the identifier 3 hex digits (11-bit) or 8 (29-bit), data upper-case
// hex. Our writer prints the FD flags nibble as 1 (BRS, how we send); candump on
// kernels 6.0+ prints 5 (BRS | FDF) for the same frame, and the parser accepts any
// nibble. canplayer replays our logs; we parse candump's.
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>

#include "fuelpump/hal/bus.hpp"
#include "fuelpump/hal/can_frame.hpp"

namespace fuelpump::hal {

// One line, without the newline.
std::string format_candump_line(const CanFrame& f, std::int64_t stamp_ns, const std::string& iface);

struct CandumpRecord {
  std::int64_t stamp_ns = 0;  // microsecond resolution
  std::string iface;
  CanFrame frame;
  std::uint8_t fd_flags = 0;  // the nibble after "##" (FD only)
};

// Parses one line (trailing newline / spaces allowed). false with *error on a line
// that is not in the format above (remote frames and len8_dlc suffixes included).
bool parse_candump_line(const std::string& line, CandumpRecord* out, std::string* error);

// Writes lines to a FILE (not owned) or to a file it opens (owned).
class CandumpWriter {
 public:
  CandumpWriter(std::FILE* f, std::string iface);
  static std::unique_ptr<CandumpWriter> open(const std::string& path, std::string iface, std::string* error);
  ~CandumpWriter();
  CandumpWriter(const CandumpWriter&) = delete;
  CandumpWriter& operator=(const CandumpWriter&) = delete;

  bool write(const CanFrame& f, std::int64_t stamp_ns);  // stamp 0: now
  bool flush();
  std::uint64_t lines() const { return lines_; }
  const std::string& iface() const { return iface_; }

 private:
  std::FILE* f_;
  bool owned_ = false;
  std::string iface_;
  std::uint64_t lines_ = 0;
};

// A bus that logs every frame it sends (wall-clock time just before sending) and
// receives (kernel time stamp) to a CandumpWriter. Works over any Bus. Sent frames are
// logged only when send() succeeded.
class LoggingBus final : public Bus {
 public:
  LoggingBus(Bus& inner, CandumpWriter& log, bool log_tx = true, bool log_rx = true)
      : inner_(inner), log_(log), log_tx_(log_tx), log_rx_(log_rx) {}

  using Bus::receive;
  bool send(const CanFrame& frame) override;
  int receive(CanFrame* out, int max, int timeout_us, std::int64_t* stamps_ns) override;
  const char* name() const override { return inner_.name(); }
  const char* last_error() const override { return inner_.last_error(); }
  BusStats stats() const override { return inner_.stats(); }

 private:
  Bus& inner_;
  CandumpWriter& log_;
  bool log_tx_;
  bool log_rx_;
};

}  // namespace fuelpump::hal
