#pragma once
// One line of console text built without printf (newlib's stdio would bring a heap).
#include <cstddef>
#include <cstdint>

#include "mps2_semihosting.hpp"

namespace fuelpump::targets::qemu_mps2 {

class ConsoleLine {
 public:
  ConsoleLine& text(const char* s) {
    while (*s != '\0') {
      put(*s++);
    }
    return *this;
  }

  ConsoleLine& decimal(std::uint64_t value) {
    char digits[20];
    std::size_t count = 0;
    do {
      digits[count++] = static_cast<char>('0' + value % 10u);
      value /= 10u;
    } while (value != 0u);
    while (count > 0u) {
      put(digits[--count]);
    }
    return *this;
  }

  ConsoleLine& hex(std::uint32_t value) {
    text("0x");
    for (int nibble = 7; nibble >= 0; --nibble) {
      const std::uint32_t digit = (value >> (4 * nibble)) & 0xFu;
      put(static_cast<char>(digit < 10u ? '0' + digit : 'a' + (digit - 10u)));
    }
    return *this;
  }

  // Newline, then out to the semihosting console.
  void print() {
    put('\n');
    buffer_[length_] = '\0';
    semihosting::write_console(buffer_);
    length_ = 0;
  }

 private:
  void put(char c) {
    if (length_ + 1u < sizeof buffer_) {
      buffer_[length_++] = c;
    }
  }

  char buffer_[200] = {};
  std::size_t length_ = 0;
};

}  // namespace fuelpump::targets::qemu_mps2
