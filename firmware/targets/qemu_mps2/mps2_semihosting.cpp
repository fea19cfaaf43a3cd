#include "mps2_semihosting.hpp"

#include <cstring>

namespace fuelpump::targets::qemu_mps2::semihosting {
namespace {

// Operation numbers: Arm "Semihosting for AArch32 and AArch64", version 3.
enum class Operation : std::uint32_t {
  kOpen = 0x01,
  kClose = 0x02,
  kWrite0 = 0x04,
  kWrite = 0x05,
  kRead = 0x06,
  kGetCommandLine = 0x15,
  kExitExtended = 0x20,
};
constexpr std::uint32_t kAdpStoppedApplicationExit = 0x20026u;

// r0 = operation, r1 = argument block; the result comes back in r0.
std::uint32_t call(Operation operation, const void* argument) {
  std::uint32_t result = 0;
  __asm__ volatile(
      "mov r0, %1\n\t"
      "mov r1, %2\n\t"
      "bkpt 0xab\n\t"
      "mov %0, r0"
      : "=r"(result)
      : "r"(static_cast<std::uint32_t>(operation)), "r"(argument)
      : "r0", "r1", "memory");
  return result;
}

std::uint32_t address_of(const void* pointer) {
  return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(pointer));
}

}  // namespace

int open(const char* path, OpenMode mode) {
  const std::uint32_t block[3] = {address_of(path), static_cast<std::uint32_t>(mode),
                                  static_cast<std::uint32_t>(std::strlen(path))};
  return static_cast<int>(call(Operation::kOpen, block));
}

bool close(int handle) {
  const std::uint32_t block[1] = {static_cast<std::uint32_t>(handle)};
  return call(Operation::kClose, block) == 0u;
}

bool write(int handle, const void* data, std::size_t bytes) {
  const std::uint32_t block[3] = {static_cast<std::uint32_t>(handle), address_of(data),
                                  static_cast<std::uint32_t>(bytes)};
  return call(Operation::kWrite, block) == 0u;  // returns the bytes NOT written
}

std::size_t read(int handle, void* data, std::size_t bytes) {
  const std::uint32_t block[3] = {static_cast<std::uint32_t>(handle), address_of(data),
                                  static_cast<std::uint32_t>(bytes)};
  const std::uint32_t not_read = call(Operation::kRead, block);  // the bytes NOT read
  return not_read <= bytes ? bytes - not_read : 0u;
}

void write_console(const char* text) { call(Operation::kWrite0, text); }

bool command_line(char* buffer, std::size_t size) {
  std::uint32_t block[2] = {address_of(buffer), static_cast<std::uint32_t>(size)};
  return call(Operation::kGetCommandLine, block) == 0u;
}

void exit(int status) {
  const std::uint32_t block[2] = {kAdpStoppedApplicationExit, static_cast<std::uint32_t>(status)};
  call(Operation::kExitExtended, block);
  for (;;) {
  }
}

}  // namespace fuelpump::targets::qemu_mps2::semihosting
