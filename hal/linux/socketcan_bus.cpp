// The one file with the host's SocketCAN calls (see socketcan_bus.hpp).
#include "fuelpump/hal/socketcan_bus.hpp"

#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/uio.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <utility>
#include <vector>

#include "linux_util.hpp"

namespace fuelpump::hal {
namespace {

static_assert(kCanEffFlag == CAN_EFF_FLAG, "CanFrame::id uses the Linux CAN_EFF_FLAG convention");

std::string af_can_refused_message(const std::string& iface, int err) {
  return "socketcan:" + iface + ": this kernel refuses AF_CAN sockets (socket(PF_CAN, SOCK_RAW, CAN_RAW): " +
         std::strerror(err) +
         "), so there is no SocketCAN here. Use the UDP transport instead, which carries the same frame "
         "bytes: udp:127.0.0.1:PORT:PEERPORT (see hal/README.md), or run the program inside tools/vcan-vm";
}

bool set_int_option(int fd, int level, int name, int value) {
  return ::setsockopt(fd, level, name, &value, sizeof value) == 0;
}

}  // namespace

bool socketcan_available(std::string* why) {
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    if (why != nullptr) *why = std::strerror(errno);
    return false;
  }
  ::close(fd);
  return true;
}

std::unique_ptr<SocketCanBus> SocketCanBus::open(const std::string& iface, const BusOptions& opt, std::string* error) {
  std::string dummy;
  std::string& err = error != nullptr ? *error : dummy;
  if (iface.empty() || iface.size() >= IFNAMSIZ) {
    err = "socketcan:" + iface + ": interface name must have 1 to " + std::to_string(IFNAMSIZ - 1) + " characters";
    return nullptr;
  }
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    const int e = errno;
    if (e == EAFNOSUPPORT || e == EPROTONOSUPPORT || e == ESOCKTNOSUPPORT || e == EPFNOSUPPORT) {
      err = af_can_refused_message(iface, e);
    } else {
      err = detail::errno_message("socketcan:" + iface + ": socket(PF_CAN, SOCK_RAW, CAN_RAW)", e);
    }
    return nullptr;
  }
  auto fail_open = [&](const std::string& what) {
    err = detail::errno_message("socketcan:" + iface + ": " + what, errno);
    ::close(fd);
    return nullptr;
  };

  // Classic and FD frames on one socket.
  if (!set_int_option(fd, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, 1)) return fail_open("setsockopt(CAN_RAW_FD_FRAMES)");
  if (!set_int_option(fd, SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, opt.receive_own ? 1 : 0)) {
    return fail_open("setsockopt(CAN_RAW_RECV_OWN_MSGS)");
  }
  if (!opt.rx_ids.empty()) {
    std::vector<can_filter> filters;
    filters.reserve(opt.rx_ids.size());
    for (std::uint32_t id : opt.rx_ids) {
      can_filter f{};
      if ((id & kCanEffFlag) != 0U) {
        f.can_id = (id & CAN_EFF_MASK) | CAN_EFF_FLAG;
        f.can_mask = CAN_EFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG;
      } else {
        f.can_id = id & CAN_SFF_MASK;
        f.can_mask = CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG;
      }
      filters.push_back(f);
    }
    const auto size = static_cast<socklen_t>(filters.size() * sizeof(can_filter));
    if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, filters.data(), size) != 0) {
      return fail_open("setsockopt(CAN_RAW_FILTER)");
    }
  }
  if (!set_int_option(fd, SOL_SOCKET, SO_TIMESTAMP, 1)) return fail_open("setsockopt(SO_TIMESTAMP)");
  if (opt.rcvbuf_bytes > 0) (void)set_int_option(fd, SOL_SOCKET, SO_RCVBUF, opt.rcvbuf_bytes);  // best effort

  ifreq ifr{};
  std::memcpy(ifr.ifr_name, iface.c_str(), iface.size() + 1U);
  if (::ioctl(fd, SIOCGIFINDEX, &ifr) != 0) {
    const int e = errno;
    ::close(fd);
    err = detail::errno_message("socketcan:" + iface + ": no such network interface", e) +
          " (create a virtual one with: ip link add dev " + iface + " type vcan && ip link set " + iface + " up)";
    return nullptr;
  }
  const int index = ifr.ifr_ifindex;
  if (::ioctl(fd, SIOCGIFMTU, &ifr) != 0) return fail_open("ioctl(SIOCGIFMTU)");
  const int mtu = ifr.ifr_mtu;

  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = index;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    const int e = errno;
    ::close(fd);
    err = detail::errno_message("socketcan:" + iface + ": bind", e);
    if (e == ENODEV) err += " ('" + iface + "' is not a CAN interface)";
    if (e == ENETDOWN) err += " (bring it up: ip link set " + iface + " up)";
    return nullptr;
  }
  return std::unique_ptr<SocketCanBus>(new SocketCanBus(fd, iface, mtu, opt.send_timeout_us));
}

SocketCanBus::SocketCanBus(int fd, std::string iface, int mtu, int send_timeout_us)
    : fd_(fd), iface_(std::move(iface)), mtu_(mtu), send_timeout_us_(send_timeout_us) {}

SocketCanBus::~SocketCanBus() { ::close(fd_); }

bool SocketCanBus::fail(const char* what) {
  error_ = detail::errno_message(iface_ + ": " + what, errno);
  return false;
}

bool SocketCanBus::send(const CanFrame& frame) {
  if (!is_well_formed(frame)) {
    error_ = iface_ + ": send: malformed frame (identifier, length or kind)";
    ++stats_.tx_errors;
    return false;
  }
  if (frame.fd && !fd_capable()) {
    error_ = iface_ + ": send: CAN FD frame on an interface with MTU " + std::to_string(mtu_) +
             " (classic CAN only; set mtu 72)";
    ++stats_.tx_errors;
    return false;
  }
  canfd_frame cf{};
  cf.can_id = frame.id;
  cf.len = frame.len;
  std::memcpy(cf.data, frame.data, frame.len);
  std::size_t size = CAN_MTU;
  if (frame.fd) {
    cf.flags = CANFD_BRS;
    size = CANFD_MTU;
  }
  const std::int64_t deadline = detail::deadline_after_us(send_timeout_us_ < 0 ? 0 : send_timeout_us_);
  for (;;) {
    const ssize_t n = ::send(fd_, &cf, size, MSG_DONTWAIT);
    if (n == static_cast<ssize_t>(size)) {
      ++stats_.tx_frames;
      return true;
    }
    if (n >= 0) {
      error_ = iface_ + ": send: short write";
      ++stats_.tx_errors;
      return false;
    }
    if (errno == EINTR) continue;
    if (errno == EAGAIN || errno == EWOULDBLOCK || errno == ENOBUFS) {
      // Transmit queue full: wait for room until the deadline.
      const int w = detail::wait_fd(fd_, POLLOUT, deadline);
      if (w > 0 && detail::monotonic_ns() < deadline) continue;
      error_ = iface_ + ": send: transmit queue full for " + std::to_string(send_timeout_us_) + " us";
      ++stats_.tx_errors;
      return false;
    }
    ++stats_.tx_errors;
    return fail("send");
  }
}

int SocketCanBus::receive(CanFrame* out, int max, int timeout_us, std::int64_t* stamps_ns) {
  if (out == nullptr || max <= 0) return 0;
  const std::int64_t deadline = timeout_us == 0 ? 0 : detail::deadline_after_us(timeout_us);
  int n = 0;
  while (n < max) {
    canfd_frame cf{};
    iovec iov{&cf, sizeof cf};
    alignas(cmsghdr) unsigned char control[detail::kStampControlSize];
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof control;
    const ssize_t r = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
    if (r < 0) {
      if (errno == EINTR) continue;
      if (errno == EAGAIN || errno == EWOULDBLOCK) {
        if (n > 0 || timeout_us == 0) break;
        const int w = detail::wait_fd(fd_, POLLIN, deadline);
        if (w == 0) break;
        if (w < 0) {
          (void)fail("ppoll");
          return -1;
        }
        continue;
      }
      (void)fail("recvmsg");
      return n > 0 ? n : -1;
    }
    const bool is_fd = r == static_cast<ssize_t>(CANFD_MTU);
    if ((!is_fd && r != static_cast<ssize_t>(CAN_MTU)) || (cf.can_id & (CAN_ERR_FLAG | CAN_RTR_FLAG)) != 0U ||
        cf.len > (is_fd ? CANFD_MAX_DLEN : CAN_MAX_DLEN)) {
      ++stats_.rx_dropped;
      continue;
    }
    CanFrame& f = out[n];
    f = CanFrame{};
    f.id = cf.can_id;
    f.fd = is_fd;
    f.len = cf.len;
    std::memcpy(f.data, cf.data, cf.len);
    if (stamps_ns != nullptr) stamps_ns[n] = detail::stamp_from_cmsg(msg);
    ++stats_.rx_frames;
    ++n;
  }
  return n;
}

}  // namespace fuelpump::hal
