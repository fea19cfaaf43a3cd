#pragma once
// Arm semihosting (the "bkpt 0xab" interface), as QEMU implements it with
// -semihosting-config enable=on,target=native: files are the host's, relative to QEMU's
// working directory. Without semihosting enabled, bkpt locks QEMU up: always run the
// ELF through tools/pil/run_pil.
#include <cstddef>
#include <cstdint>

namespace fuelpump::targets::qemu_mps2::semihosting {

enum class OpenMode : std::uint32_t { kReadBinary = 1, kWriteBinary = 5 };

// Host file handle, or -1.
int open(const char* path, OpenMode mode);
bool close(int handle);
// True when all `bytes` were written.
bool write(int handle, const void* data, std::size_t bytes);
// Bytes actually read (less than asked at end of file).
std::size_t read(int handle, void* data, std::size_t bytes);
// Text to QEMU's semihosting console (its stdout or stderr, see tools/pil/README.md).
void write_console(const char* text);
// The -semihosting-config arg=... values, joined by spaces, NUL-terminated.
bool command_line(char* buffer, std::size_t size);
// QEMU exits with `status` (SYS_EXIT_EXTENDED, ADP_Stopped_ApplicationExit).
[[noreturn]] void exit(int status);

}  // namespace fuelpump::targets::qemu_mps2::semihosting
