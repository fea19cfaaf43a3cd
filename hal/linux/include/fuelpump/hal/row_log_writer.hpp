#pragma once
// A CSV log streamed as a run goes: each row is formatted into a fixed stdio buffer
// (1 MiB) that goes to the file when full, so memory does not grow with the run.
// The header is written on open; each row by the caller's formatter, which gets the
// row's index (0, 1, ...). Used by fuelpump-fw's step log and fuelpump-plant's
// plant.csv; knows nothing of what a row holds.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>

namespace fuelpump::hal {

template <typename Row>
class RowLogWriter {
 public:
  // Formats and writes one row; false when the write failed.
  using FormatRow = bool (*)(std::FILE*, std::uint64_t index, const Row&);
  static constexpr std::size_t kBuffer = std::size_t{1} << 20;

  // Opens path and writes the header; nullptr (and *error, if given) when it cannot be opened.
  static std::unique_ptr<RowLogWriter> open(const std::string& path, const char* header, FormatRow format,
                                            std::string* error = nullptr) {
    std::FILE* f = std::fopen(path.c_str(), "w");
    if (f == nullptr) {
      if (error != nullptr) *error = "cannot write " + path;
      return nullptr;
    }
    std::unique_ptr<RowLogWriter> w(new RowLogWriter(f, format));
    if (std::setvbuf(f, w->buffer_.get(), _IOFBF, kBuffer) != 0 || std::fprintf(f, "%s\n", header) < 0) {
      w->ok_ = false;
    }
    return w;
  }
  ~RowLogWriter() { (void)close(); }
  RowLogWriter(const RowLogWriter&) = delete;
  RowLogWriter& operator=(const RowLogWriter&) = delete;

  void write(const Row& r) {
    if (f_ == nullptr) return;
    ok_ = format_(f_, rows_, r) && ok_;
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
  RowLogWriter(std::FILE* f, FormatRow format) : f_(f), format_(format), buffer_(new char[kBuffer]()) {}
  std::FILE* f_;
  FormatRow format_;
  std::unique_ptr<char[]> buffer_;  // zeroed (touched once: flat RSS); outlives f_: close() runs before it is freed
  bool ok_ = true;
  std::uint64_t rows_ = 0;
};

}  // namespace fuelpump::hal
