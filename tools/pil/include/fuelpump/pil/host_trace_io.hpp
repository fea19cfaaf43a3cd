#pragma once
// Host side of the PIL file format (fuelpump/pil/trace_format.hpp): whole-record reads
// and writes with std::FILE, for trace generators and the host runner.
#include <cstddef>
#include <cstdint>
#include <cstdio>

#include "fuelpump/pil/trace_format.hpp"

namespace fuelpump::pil {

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
