#pragma once
// Internal helpers of the Linux transports (not installed, not for the firmware).
#include <sys/socket.h>

#include <cstdint>
#include <string>

namespace fuelpump::hal::detail {

std::int64_t monotonic_ns();

// Deadline for a timeout in microseconds: < 0 means none (returned as -1).
std::int64_t deadline_after_us(int timeout_us);

// Waits until fd reports `events` or the deadline (monotonic ns, -1 = none) passes.
// 1: ready, 0: deadline passed, -1: error (errno set). EINTR is retried.
int wait_fd(int fd, short events, std::int64_t deadline_ns);

// SCM_TIMESTAMP of a received message in ns since the epoch, 0 if absent.
std::int64_t stamp_from_cmsg(msghdr& msg);

// "what: strerror(errno)".
std::string errno_message(const std::string& what, int err);

// Room for one SCM_TIMESTAMP control message.
inline constexpr std::size_t kStampControlSize = 64;

}  // namespace fuelpump::hal::detail
