#include "linux_util.hpp"

#include <poll.h>
#include <sys/time.h>
#include <time.h>

#include <cerrno>
#include <cstring>

#include "fuelpump/hal/bus_options.hpp"

namespace fuelpump::hal {

std::int64_t realtime_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + static_cast<std::int64_t>(ts.tv_nsec);
}

namespace detail {

std::int64_t monotonic_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + static_cast<std::int64_t>(ts.tv_nsec);
}

std::int64_t deadline_after_us(int timeout_us) {
  if (timeout_us < 0) return -1;
  return monotonic_ns() + static_cast<std::int64_t>(timeout_us) * 1000;
}

int wait_fd(int fd, short events, std::int64_t deadline_ns) {
  for (;;) {
    pollfd p{fd, events, 0};
    timespec ts{};
    timespec* tsp = nullptr;
    if (deadline_ns >= 0) {
      std::int64_t left = deadline_ns - monotonic_ns();
      if (left < 0) left = 0;
      ts.tv_sec = static_cast<time_t>(left / 1000000000LL);
      ts.tv_nsec = static_cast<long>(left % 1000000000LL);
      tsp = &ts;
    }
    const int n = ::ppoll(&p, 1, tsp, nullptr);
    if (n > 0) return 1;
    if (n == 0) return 0;
    if (errno != EINTR) return -1;
  }
}

std::int64_t stamp_from_cmsg(msghdr& msg) {
  for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
    if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_TIMESTAMP && c->cmsg_len >= CMSG_LEN(sizeof(timeval))) {
      timeval tv{};
      std::memcpy(&tv, CMSG_DATA(c), sizeof tv);
      return static_cast<std::int64_t>(tv.tv_sec) * 1000000000LL + static_cast<std::int64_t>(tv.tv_usec) * 1000LL;
    }
  }
  return 0;
}

std::string errno_message(const std::string& what, int err) { return what + ": " + std::strerror(err); }

}  // namespace detail
}  // namespace fuelpump::hal
