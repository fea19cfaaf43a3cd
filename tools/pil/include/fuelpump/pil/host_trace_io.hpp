#pragma once
// Host side of the PIL file format (fuelpump/pil/trace_format.hpp): whole-record reads
// and writes with std::FILE, for trace generators and the host runner.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "fuelpump/pil/trace_format.hpp"

namespace fuelpump::pil {

// The command line of every trace generator: `<trace file> <steps>`, steps a whole
// number in [1, 1e9]. False (usage or the reason printed, the caller exits 2) otherwise.
inline bool parse_generator_args(int argc, char** argv, const char*& path, std::uint64_t& steps) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s <trace file> <steps>\n", argv[0]);
    return false;
  }
  char* end = nullptr;
  const char* text = argv[2];
  const unsigned long long n = text[0] >= '0' && text[0] <= '9' ? std::strtoull(text, &end, 10) : 0ULL;
  if (end == nullptr || *end != '\0' || n < 1ULL || n > 1000000000ULL) {
    std::fprintf(stderr, "%s: steps '%s' is not a whole number in [1, 1e9]\n", argv[0], text);
    return false;
  }
  path = argv[1];
  steps = n;
  return true;
}

class HostFile {
 public:
  HostFile(const char* path, const char* mode) : file_(std::fopen(path, mode)) {}
  ~HostFile() { close(); }
  HostFile(const HostFile&) = delete;
  HostFile& operator=(const HostFile&) = delete;

  bool is_open() const { return file_ != nullptr; }
  bool read(void* data, std::size_t bytes) { return std::fread(data, 1, bytes, file_) == bytes; }
  bool write(const void* data, std::size_t bytes) {
    return std::fwrite(data, 1, bytes, file_) == bytes;
  }
  // False if any buffered write failed.
  bool close() {
    const bool ok = file_ == nullptr || std::fclose(file_) == 0;
    file_ = nullptr;
    return ok;
  }

 private:
  std::FILE* file_;
};

// Writes an input trace: header, then `record_count` records of `Record`.
template <typename Record>
class InputTraceWriter {
 public:
  InputTraceWriter(const char* path, std::uint64_t record_count)
      : file_(path, "wb"), remaining_(record_count) {
    const TraceHeader header = make_header(kInputMagic, sizeof(Record), record_count);
    ok_ = file_.is_open() && file_.write(&header, sizeof header);
  }

  bool append(const Record& record) {
    if (!ok_ || remaining_ == 0u || !file_.write(&record, sizeof record)) {
      ok_ = false;
      return false;
    }
    --remaining_;
    return true;
  }

  // True when every announced record was written and the file closed cleanly.
  bool finish() { return file_.close() && ok_ && remaining_ == 0u; }

 private:
  HostFile file_;
  std::uint64_t remaining_;
  bool ok_ = false;
};

}  // namespace fuelpump::pil
