#include "fuelpump/hal/candump_log.hpp"

#include <cerrno>
#include <cstring>
#include <limits>
#include <string>
#include <utility>

#include "fuelpump/hal/bus_options.hpp"

namespace fuelpump::hal {
namespace {

constexpr char kHex[] = "0123456789ABCDEF";

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

bool all_digits(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
  }
  return true;
}

}  // namespace

std::string format_candump_line(const CanFrame& f, std::int64_t stamp_ns, const std::string& iface) {
  if (stamp_ns < 0) stamp_ns = 0;
  const auto us_total = static_cast<unsigned long long>(stamp_ns / 1000);
  char head[48];
  std::snprintf(head, sizeof head, "(%010llu.%06llu) ", us_total / 1000000ULL, us_total % 1000000ULL);
  std::string s = head;
  s += iface;
  s += ' ';
  char id[16];
  if ((f.id & kCanEffFlag) != 0U) {
    std::snprintf(id, sizeof id, "%08X", static_cast<unsigned>(f.id & kCanEffMask));
  } else {
    std::snprintf(id, sizeof id, "%03X", static_cast<unsigned>(f.id & kCanSffMask));
  }
  s += id;
  s += f.fd ? "##1" : "#";
  const unsigned len = f.len <= kFdMaxLen ? f.len : kFdMaxLen;
  for (unsigned i = 0; i < len; ++i) {
    s += kHex[f.data[i] >> 4U];
    s += kHex[f.data[i] & 0x0FU];
  }
  return s;
}

bool parse_candump_line(const std::string& line_in, CandumpRecord* out, std::string* error) {
  std::string dummy;
  std::string& err = error != nullptr ? *error : dummy;
  std::string line = line_in;
  while (!line.empty() && (line.back() == '\n' || line.back() == '\r' || line.back() == ' ')) line.pop_back();
  CandumpRecord r;
  // (SECONDS.MICROS)
  if (line.empty() || line[0] != '(') {
    err = "candump line must start with '(': " + line;
    return false;
  }
  const std::size_t close = line.find(')');
  const std::size_t dot = line.find('.');
  if (close == std::string::npos || dot == std::string::npos || dot > close) {
    err = "candump line: bad time stamp: " + line;
    return false;
  }
  const std::string sec = line.substr(1, dot - 1);
  const std::string usec = line.substr(dot + 1, close - dot - 1);
  if (!all_digits(sec) || sec.size() > 12 || usec.size() != 6 || !all_digits(usec)) {
    err = "candump line: time stamp is not SECONDS.MICROSECONDS (6 digits): " + line;
    return false;
  }
  // At most 12 digits (checked above), so stoll cannot throw; the product must
  // still fit the int64 nanoseconds (up to 9223372036.854775 s, the year 2262).
  const long long sec_v = std::stoll(sec);
  const long long usec_ns = std::stoll(usec) * 1000LL;
  if (sec_v > (std::numeric_limits<std::int64_t>::max() - usec_ns) / 1000000000LL) {
    err = "candump line: time stamp beyond 9223372036.854775 s (int64 ns): " + line;
    return false;
  }
  r.stamp_ns = sec_v * 1000000000LL + usec_ns;
  // " IFACE "
  if (close + 1 >= line.size() || line[close + 1] != ' ') {
    err = "candump line: expected ' ' after the time stamp: " + line;
    return false;
  }
  const std::size_t sp = line.find(' ', close + 2);
  if (sp == std::string::npos || sp == close + 2) {
    err = "candump line: expected 'IFACE FRAME' after the time stamp: " + line;
    return false;
  }
  r.iface = line.substr(close + 2, sp - close - 2);
  const std::string frame = line.substr(sp + 1);
  // ID#DATA | ID##FDATA
  const std::size_t hash = frame.find('#');
  if (hash == std::string::npos) {
    err = "candump line: frame has no '#': " + frame;
    return false;
  }
  const std::string id = frame.substr(0, hash);
  if (id.size() != 3 && id.size() != 8) {
    err = "candump line: identifier must have 3 (11-bit) or 8 (29-bit) hex digits: " + frame;
    return false;
  }
  std::uint32_t idv = 0;
  for (char c : id) {
    const int h = hex_value(c);
    if (h < 0) {
      err = "candump line: identifier is not hex: " + frame;
      return false;
    }
    idv = (idv << 4U) | static_cast<std::uint32_t>(h);
  }
  if (id.size() == 3) {
    if (idv > kCanSffMask) {
      err = "candump line: 11-bit identifier above 7FF: " + frame;
      return false;
    }
    r.frame.id = idv;
  } else {
    if (idv > kCanEffMask) {
      err = "candump line: 29-bit identifier above 1FFFFFFF: " + frame;
      return false;
    }
    r.frame.id = idv | kCanEffFlag;
  }
  std::size_t pos = hash + 1;
  if (pos < frame.size() && frame[pos] == '#') {
    r.frame.fd = true;
    ++pos;
    const int fl = pos < frame.size() ? hex_value(frame[pos]) : -1;
    if (fl < 0) {
      err = "candump line: CAN FD frame needs a flags nibble after '##': " + frame;
      return false;
    }
    r.fd_flags = static_cast<std::uint8_t>(fl);
    ++pos;
  } else if (pos < frame.size() && (frame[pos] == 'R' || frame[pos] == 'r')) {
    err = "candump line: remote frames are not supported: " + frame;
    return false;
  }
  const std::string hex = frame.substr(pos);
  if (hex.size() % 2U != 0U) {
    err = "candump line: odd number of hex digits in the data: " + frame;
    return false;
  }
  const std::size_t len = hex.size() / 2U;
  if (r.frame.fd ? (len > kFdMaxLen || !is_valid_fd_length(static_cast<unsigned>(len))) : len > kClassicMaxLen) {
    err = "candump line: " + std::to_string(len) + " data bytes is not a valid " +
          (r.frame.fd ? "CAN FD" : "classic CAN") + " length: " + frame;
    return false;
  }
  for (std::size_t i = 0; i < len; ++i) {
    const int hi = hex_value(hex[2 * i]);
    const int lo = hex_value(hex[2 * i + 1]);
    if (hi < 0 || lo < 0) {
      err = "candump line: data is not hex: " + frame;
      return false;
    }
    r.frame.data[i] = static_cast<std::uint8_t>((hi << 4) | lo);
  }
  r.frame.len = static_cast<std::uint8_t>(len);
  if (out != nullptr) *out = r;
  return true;
}

CandumpWriter::CandumpWriter(std::FILE* f, std::string iface) : f_(f), iface_(std::move(iface)) {}

std::unique_ptr<CandumpWriter> CandumpWriter::open(const std::string& path, std::string iface, std::string* error) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) {
    if (error != nullptr) *error = "cannot open candump log '" + path + "': " + std::strerror(errno);
    return nullptr;
  }
  auto w = std::make_unique<CandumpWriter>(f, std::move(iface));
  w->owned_ = true;
  return w;
}

CandumpWriter::~CandumpWriter() {
  if (owned_ && f_ != nullptr) std::fclose(f_);
}

bool CandumpWriter::write(const CanFrame& f, std::int64_t stamp_ns) {
  if (f_ == nullptr) return false;
  const std::string s = format_candump_line(f, stamp_ns != 0 ? stamp_ns : realtime_ns(), iface_);
  if (std::fprintf(f_, "%s\n", s.c_str()) < 0) return false;
  ++lines_;
  return true;
}

bool CandumpWriter::flush() { return f_ != nullptr && std::fflush(f_) == 0; }

bool LoggingBus::send(const CanFrame& frame) {
  const std::int64_t t = realtime_ns();  // before: the receiver's kernel stamp is taken during send()
  const bool ok = inner_.send(frame);
  if (ok && log_tx_) (void)log_.write(frame, t);
  return ok;
}

int LoggingBus::receive(CanFrame* out, int max, int timeout_us, std::int64_t* stamps_ns) {
  std::int64_t local[64];
  std::int64_t* stamps = stamps_ns;
  int limit = max;
  if (stamps == nullptr) {
    stamps = local;
    if (limit > 64) limit = 64;
  }
  const int n = inner_.receive(out, limit, timeout_us, stamps);
  if (log_rx_) {
    for (int i = 0; i < n; ++i) (void)log_.write(out[i], stamps[i]);
  }
  return n;
}

}  // namespace fuelpump::hal
