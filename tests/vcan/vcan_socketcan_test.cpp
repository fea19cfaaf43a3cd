// Real SocketCAN test on vcan0: raw sockets, CAN FD, filters, own-message echo.
//
// Runs inside the VM of tools/vcan-vm (the host kernel may lack CAN), linked -static.
//
//   vcan_socketcan_test [--iface IF] selftest
//       one socket sends classic, extended and 64-byte CAN FD frames plus one whose id
//       the receiver's filter rejects; a filtered FD receiver, a classic-only receiver and
//       the sender (CAN_RAW_RECV_OWN_MSGS) check ids, lengths, flags and bytes.
//   vcan_socketcan_test [--iface IF] send
//       sends the interop set: 321#1122334455667788, 1ABCDE01#010203 and
//       456##1 with 64 bytes (i * 3 + 1) & 0xFF (for a candump -L comparison; candump
//       shows the flags as 5 on kernels that add CANFD_FDF).
//   vcan_socketcan_test [--iface IF] recv --id HEX --data HEX [--fd]
//                       [--timeout-ms N] [--ready-file PATH]
//       waits for one frame with that id (kernel filter), checks its data and kind
//       (--fd: a CAN FD frame with BRS, as cansend's 456##1...),
//       prints it as candump does (123#DEADBEEF, 456##1...); PATH is created once the
//       socket is bound, so a script can start the sender only then.
//
// Exit status 0 when every check passed, 1 otherwise, 2 on bad usage.

#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace {

int g_failures = 0;
int g_passes = 0;

void check(bool ok, const std::string& what) {
  if (ok) {
    ++g_passes;
    std::printf("ok   %s\n", what.c_str());
  } else {
    ++g_failures;
    std::printf("FAIL %s\n", what.c_str());
  }
  std::fflush(stdout);
}

[[noreturn]] void die(const std::string& what) {
  std::fprintf(stderr, "vcan_socketcan_test: %s: %s\n", what.c_str(), std::strerror(errno));
  std::exit(1);
}

// One received frame, classic or FD, as the kernel handed it over.
struct Rx {
  canfd_frame frame{};
  ssize_t nbytes = 0;  // CAN_MTU (16) for classic, CANFD_MTU (72) for FD
  int msg_flags = 0;   // MSG_CONFIRM marks our own frame echoed back
};

class CanSocket {
 public:
  CanSocket(const std::string& iface, bool fd_frames, bool recv_own) {
    fd_ = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
    if (fd_ < 0) die("socket(PF_CAN, SOCK_RAW, CAN_RAW)");
    const int on = 1;
    if (fd_frames && ::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &on, sizeof on) != 0)
      die("setsockopt CAN_RAW_FD_FRAMES");
    if (recv_own && ::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &on, sizeof on) != 0)
      die("setsockopt CAN_RAW_RECV_OWN_MSGS");
    const unsigned index = ::if_nametoindex(iface.c_str());
    if (index == 0) die("if_nametoindex(" + iface + ")");
    sockaddr_can addr{};
    addr.can_family = AF_CAN;
    addr.can_ifindex = static_cast<int>(index);
    if (::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) die("bind " + iface);
  }
  CanSocket(const CanSocket&) = delete;
  CanSocket& operator=(const CanSocket&) = delete;
  ~CanSocket() { ::close(fd_); }

  void set_filter(const std::vector<can_filter>& filters) {
    const auto size = static_cast<socklen_t>(filters.size() * sizeof(can_filter));
    if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, filters.data(), size) != 0)
      die("setsockopt CAN_RAW_FILTER");
  }

  // Classic frames go out as struct can_frame (16 bytes), FD frames as canfd_frame (72).
  ssize_t send_classic(const can_frame& f) { return ::write(fd_, &f, sizeof f); }
  ssize_t send_fd(const canfd_frame& f) { return ::write(fd_, &f, sizeof f); }

  // Waits up to timeout_ms for one frame; false on timeout.
  bool receive(Rx& rx, int timeout_ms) {
    pollfd p{fd_, POLLIN, 0};
    const int n = ::poll(&p, 1, timeout_ms);
    if (n < 0) die("poll");
    if (n == 0) return false;
    iovec iov{&rx.frame, sizeof rx.frame};
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    rx.nbytes = ::recvmsg(fd_, &msg, 0);
    if (rx.nbytes < 0) die("recvmsg");
    rx.msg_flags = msg.msg_flags;
    return true;
  }

  int mtu(const std::string& iface) const {
    ifreq ifr{};
    std::snprintf(ifr.ifr_name, sizeof ifr.ifr_name, "%s", iface.c_str());
    if (::ioctl(fd_, SIOCGIFMTU, &ifr) != 0) die("ioctl SIOCGIFMTU");
    return ifr.ifr_mtu;
  }

 private:
  int fd_ = -1;
};

constexpr int kFrameTimeoutMs = 3000;  // generous: TCG has multi-millisecond spikes
constexpr int kQuietMs = 300;          // "nothing more arrives" window

can_frame classic(canid_t id, std::vector<std::uint8_t> data) {
  can_frame f{};
  f.can_id = id;
  f.len = static_cast<std::uint8_t>(data.size());
  std::memcpy(f.data, data.data(), data.size());
  return f;
}

canfd_frame fd64(canid_t id) {
  canfd_frame f{};
  f.can_id = id;
  f.len = CANFD_MAX_DLEN;
  f.flags = CANFD_BRS;
  for (std::size_t i = 0; i < CANFD_MAX_DLEN; ++i) f.data[i] = static_cast<std::uint8_t>((i * 3 + 1) & 0xFFU);
  return f;
}

// The interop set; tests/vcan/interop.sh spells out the same frames independently.
const can_frame kInteropClassic = classic(0x321, {0x11, 0x22, 0x33, 0x44, 0x55, 0x66, 0x77, 0x88});
const can_frame kInteropExtended = classic(0x1ABCDE01U | CAN_EFF_FLAG, {0x01, 0x02, 0x03});
const canfd_frame kInteropFd = fd64(0x456);

std::string hex_id(canid_t id) {
  char buf[16];
  if (id & CAN_EFF_FLAG)
    std::snprintf(buf, sizeof buf, "%08X", id & CAN_EFF_MASK);
  else
    std::snprintf(buf, sizeof buf, "%03X", id & CAN_SFF_MASK);
  return buf;
}

std::string format(const Rx& rx) {  // candump's compact notation
  std::string s = hex_id(rx.frame.can_id);
  const bool is_fd = rx.nbytes == static_cast<ssize_t>(CANFD_MTU);
  if (is_fd) {
    char flags[8];
    std::snprintf(flags, sizeof flags, "##%X", rx.frame.flags & 0xFU);
    s += flags;
  } else {
    s += "#";
  }
  for (std::size_t i = 0; i < rx.frame.len; ++i) {
    char b[4];
    std::snprintf(b, sizeof b, "%02X", rx.frame.data[i]);
    s += b;
  }
  return s;
}

bool same_bytes(const Rx& rx, const std::uint8_t* data, std::size_t len) {
  return rx.frame.len == len && std::memcmp(rx.frame.data, data, len) == 0;
}

bool expect_classic(CanSocket& s, const char* who, const can_frame& want, bool own) {
  Rx rx;
  const std::string tag = std::string(who) + " " + hex_id(want.can_id) + ": ";
  if (!s.receive(rx, kFrameTimeoutMs)) {
    check(false, tag + "received within " + std::to_string(kFrameTimeoutMs) + " ms");
    return false;
  }
  check(rx.nbytes == static_cast<ssize_t>(CAN_MTU), tag + "classic frame, " + std::to_string(rx.nbytes) + " bytes == CAN_MTU");
  check(rx.frame.can_id == want.can_id, tag + "id " + hex_id(rx.frame.can_id));
  check(same_bytes(rx, want.data, want.len), tag + "len " + std::to_string(rx.frame.len) + " and data " + format(rx));
  check(((rx.msg_flags & MSG_CONFIRM) != 0) == own, tag + (own ? "MSG_CONFIRM set (own frame)" : "MSG_CONFIRM clear"));
  return true;
}

bool expect_fd(CanSocket& s, const char* who, const canfd_frame& want, bool own) {
  Rx rx;
  const std::string tag = std::string(who) + " " + hex_id(want.can_id) + ": ";
  if (!s.receive(rx, kFrameTimeoutMs)) {
    check(false, tag + "received within " + std::to_string(kFrameTimeoutMs) + " ms");
    return false;
  }
  check(rx.nbytes == static_cast<ssize_t>(CANFD_MTU), tag + "FD frame, " + std::to_string(rx.nbytes) + " bytes == CANFD_MTU");
  check(rx.frame.can_id == want.can_id, tag + "id " + hex_id(rx.frame.can_id));
  check(rx.frame.len == CANFD_MAX_DLEN, tag + "len " + std::to_string(rx.frame.len) + " == 64");
  check((rx.frame.flags & CANFD_BRS) != 0, tag + "BRS flag kept");
  check(same_bytes(rx, want.data, want.len), tag + "64 data bytes match");
  check(((rx.msg_flags & MSG_CONFIRM) != 0) == own, tag + (own ? "MSG_CONFIRM set (own frame)" : "MSG_CONFIRM clear"));
  return true;
}

void expect_quiet(CanSocket& s, const char* who) {
  Rx rx;
  const bool got = s.receive(rx, kQuietMs);
  check(!got, std::string(who) + ": no further frame" + (got ? " (got " + format(rx) + ")" : ""));
}

int selftest(const std::string& iface) {
  CanSocket tx(iface, /*fd_frames=*/true, /*recv_own=*/true);
  CanSocket rx_fd(iface, /*fd_frames=*/true, /*recv_own=*/false);
  CanSocket rx_classic(iface, /*fd_frames=*/false, /*recv_own=*/false);

  check(tx.mtu(iface) == static_cast<int>(CANFD_MTU), iface + " MTU " + std::to_string(tx.mtu(iface)) + " == CANFD_MTU (72)");

  // Accept exactly 0x123 and 0x456 (standard, data frames) and 0x1ABCDE01 (extended).
  constexpr canid_t kStdMask = CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG;
  constexpr canid_t kExtMask = CAN_EFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG;
  rx_fd.set_filter({{0x123, kStdMask}, {0x456, kStdMask}, {0x1ABCDE01U | CAN_EFF_FLAG, kExtMask}});

  const can_frame c1 = classic(0x123, {0xDE, 0xAD, 0xBE, 0xEF, 0x01, 0x02, 0x03, 0x04});
  const can_frame rejected = classic(0x124, {0xBA, 0xD0});  // one bit off 0x123: filtered out
  const can_frame ext = classic(0x1ABCDE01U | CAN_EFF_FLAG, {0x01, 0x02, 0x03});
  const canfd_frame fd = fd64(0x456);

  check(tx.send_classic(c1) == static_cast<ssize_t>(CAN_MTU), "send classic 123 (8 bytes)");
  check(tx.send_classic(rejected) == static_cast<ssize_t>(CAN_MTU), "send classic 124 (filter rejects it)");
  check(tx.send_classic(ext) == static_cast<ssize_t>(CAN_MTU), "send extended 1ABCDE01 (3 bytes)");
  check(tx.send_fd(fd) == static_cast<ssize_t>(CANFD_MTU), "send CAN FD 456 (64 bytes, BRS)");

  // Without CAN_RAW_FD_FRAMES a socket may not send FD frames.
  {
    errno = 0;
    const ssize_t n = rx_classic.send_fd(fd);
    check(n < 0 && errno == EINVAL, "classic-only socket refuses to send an FD frame (EINVAL)");
  }

  // Filtered FD-capable receiver: 123, 1ABCDE01, 456 in order, never 124.
  expect_classic(rx_fd, "rx_fd", c1, false);
  expect_classic(rx_fd, "rx_fd", ext, false);
  expect_fd(rx_fd, "rx_fd", fd, false);
  expect_quiet(rx_fd, "rx_fd (124 filtered out)");

  // Unfiltered classic receiver: all classic frames (124 too), never the FD frame.
  expect_classic(rx_classic, "rx_classic", c1, false);
  expect_classic(rx_classic, "rx_classic", rejected, false);
  expect_classic(rx_classic, "rx_classic", ext, false);
  expect_quiet(rx_classic, "rx_classic (FD frame not delivered)");

  // The sender gets every frame it sent back, flagged MSG_CONFIRM.
  expect_classic(tx, "tx own", c1, true);
  expect_classic(tx, "tx own", rejected, true);
  expect_classic(tx, "tx own", ext, true);
  expect_fd(tx, "tx own", fd, true);
  expect_quiet(tx, "tx own");

  std::printf("vcan_socketcan_test selftest: %d passed, %d failed\n", g_passes, g_failures);
  return g_failures == 0 ? 0 : 1;
}

int send_interop(const std::string& iface) {
  CanSocket tx(iface, /*fd_frames=*/true, /*recv_own=*/false);
  check(tx.send_classic(kInteropClassic) == static_cast<ssize_t>(CAN_MTU), "send 321#1122334455667788");
  check(tx.send_classic(kInteropExtended) == static_cast<ssize_t>(CAN_MTU), "send 1ABCDE01#010203");
  check(tx.send_fd(kInteropFd) == static_cast<ssize_t>(CANFD_MTU), "send 456##1 (64 bytes)");
  return g_failures == 0 ? 0 : 1;
}

bool parse_hex(const std::string& s, std::vector<std::uint8_t>& out) {
  if (s.size() % 2 != 0) return false;
  out.clear();
  for (std::size_t i = 0; i < s.size(); i += 2) {
    char* end = nullptr;
    const std::string byte = s.substr(i, 2);
    const unsigned long v = std::strtoul(byte.c_str(), &end, 16);
    if (*end != '\0') return false;
    out.push_back(static_cast<std::uint8_t>(v));
  }
  return true;
}

int recv_one(const std::string& iface, const std::string& id_hex, const std::string& data_hex, bool want_fd,
             int timeout_ms, const std::string& ready_file) {
  char* end = nullptr;
  const unsigned long id_value = std::strtoul(id_hex.c_str(), &end, 16);
  std::vector<std::uint8_t> data;
  if (id_hex.empty() || *end != '\0' || id_value > CAN_EFF_MASK || !parse_hex(data_hex, data) ||
      data.size() > (want_fd ? CANFD_MAX_DLEN : CAN_MAX_DLEN)) {
    std::fprintf(stderr, "vcan_socketcan_test recv: bad --id or --data\n");
    return 2;
  }
  // Like candump: more than three hex digits means an extended id.
  const bool extended = id_hex.size() > 3;
  const canid_t id = static_cast<canid_t>(id_value) | (extended ? CAN_EFF_FLAG : 0U);

  CanSocket rx(iface, /*fd_frames=*/true, /*recv_own=*/false);
  rx.set_filter({{id, (extended ? CAN_EFF_MASK : CAN_SFF_MASK) | CAN_EFF_FLAG | CAN_RTR_FLAG}});
  if (!ready_file.empty()) {
    std::FILE* f = std::fopen(ready_file.c_str(), "w");
    if (f == nullptr) die("create " + ready_file);
    std::fclose(f);
  }
  Rx got;
  if (!rx.receive(got, timeout_ms)) {
    check(false, "frame " + hex_id(id) + " received within " + std::to_string(timeout_ms) + " ms");
    return 1;
  }
  std::printf("received %s\n", format(got).c_str());
  const bool is_fd = got.nbytes == static_cast<ssize_t>(CANFD_MTU);
  check(got.frame.can_id == id, "id " + hex_id(got.frame.can_id));
  check(is_fd == want_fd, std::string(want_fd ? "CAN FD" : "classic") + " frame (" + std::to_string(got.nbytes) + " bytes)");
  check(same_bytes(got, data.data(), data.size()), "data " + data_hex);
  if (want_fd) check((got.frame.flags & CANFD_BRS) != 0, "BRS flag set");
  return g_failures == 0 ? 0 : 1;
}

int usage() {
  std::fprintf(stderr,
               "usage: vcan_socketcan_test [--iface IF] selftest\n"
               "       vcan_socketcan_test [--iface IF] send\n"
               "       vcan_socketcan_test [--iface IF] recv --id HEX --data HEX [--fd]\n"
               "                           [--timeout-ms N] [--ready-file PATH]\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::string iface = "vcan0";
  std::string mode;
  std::string id_hex;
  std::string data_hex;
  std::string ready_file;
  bool want_fd = false;
  int timeout_ms = 10000;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "vcan_socketcan_test: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--iface") {
      iface = value();
    } else if (a == "--id") {
      id_hex = value();
    } else if (a == "--data") {
      data_hex = value();
    } else if (a == "--fd") {
      want_fd = true;
    } else if (a == "--timeout-ms") {
      timeout_ms = std::atoi(value().c_str());
    } else if (a == "--ready-file") {
      ready_file = value();
    } else if (mode.empty() && (a == "selftest" || a == "send" || a == "recv")) {
      mode = a;
    } else {
      return usage();
    }
  }
  if (mode == "selftest") return selftest(iface);
  if (mode == "send") return send_interop(iface);
  if (mode == "recv") return recv_one(iface, id_hex, data_hex, want_fd, timeout_ms, ready_file);
  return usage();
}
