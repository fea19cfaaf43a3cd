#include "fuelpump/hal/udp_bus.hpp"

#include <arpa/inet.h>
#include <linux/filter.h>
#include <netinet/in.h>
#include <poll.h>
#include <sched.h>
#include <sys/socket.h>
#include <sys/uio.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <utility>

#include "linux_util.hpp"

namespace fuelpump::hal {

namespace {

// Classic BPF for a UDP socket (the program sees the UDP header, 8 bytes, then the
// datagram): a datagram of another length than one frame is passed on (user space
// drops and counts it by reason); a frame's identifier (bytes 0..3 of the datagram,
// little-endian; BPF loads big-endian) in ids is passed on; anything else is dropped.
constexpr std::size_t kMaxKernelFilterIds = 200;  // jump offsets are 8 bits

std::uint32_t byte_swapped(std::uint32_t v) {
  return ((v & 0xFFU) << 24U) | ((v & 0xFF00U) << 8U) | ((v >> 8U) & 0xFF00U) | (v >> 24U);
}

// With a subsample (BusOptions::subsample_*): a frame of that identifier passes only
// when its counter (data bytes 0..3, little-endian, assembled byte by byte: BPF loads
// words big-endian) modulo the modulus is below subsample_first. Jump offsets count
// from the next instruction.
std::vector<sock_filter> id_filter_program(const std::vector<std::uint32_t>& ids, const BusOptions& opt) {
  constexpr std::uint32_t kUdpHeader = 8;
  constexpr std::uint32_t kData = kUdpHeader + 8;  // the frame's data in the datagram (to_datagram)
  const bool gate = opt.subsample_modulus != 0U;
  constexpr std::size_t kGateLength = 16;  // the id test and the 15 instructions of the counter test
  const std::size_t ids_at = 3 + (gate ? kGateLength : 0);
  const std::size_t drop_at = ids_at + ids.size();
  const std::size_t accept_at = drop_at + 1;
  std::vector<sock_filter> prog;
  auto to = [&prog](std::size_t target) { return static_cast<std::uint8_t>(target - (prog.size() + 1)); };
  prog.push_back(BPF_STMT(BPF_LD | BPF_W | BPF_LEN, 0));
  // length != header + one frame: accept (user space drops and counts it)
  prog.push_back(BPF_JUMP(BPF_JMP | BPF_JEQ | BPF_K, kUdpHeader + kUdpDatagramSize, 0, to(accept_at)));
  prog.push_back(BPF_STMT(BPF_LD | BPF_W | BPF_ABS, kUdpHeader));
  if (gate) {
    prog.push_back(BPF_JUMP(BPF_JMP | BPF_JEQ | BPF_K, byte_swapped(opt.subsample_id), 0, to(ids_at)));
    for (std::uint32_t b = 3;; --b) {  // A = d[3] << 24 | d[2] << 16 | d[1] << 8 | d[0]
      prog.push_back(BPF_STMT(BPF_LD | BPF_B | BPF_ABS, kData + b));
      if (b != 3U) prog.push_back(BPF_STMT(BPF_ALU | BPF_OR | BPF_X, 0));
      if (b == 0U) break;
      prog.push_back(BPF_STMT(BPF_ALU | BPF_LSH | BPF_K, 8));
      prog.push_back(BPF_STMT(BPF_MISC | BPF_TAX, 0));
    }
    prog.push_back(BPF_STMT(BPF_ALU | BPF_MOD | BPF_K, opt.subsample_modulus));
    // at or above: drop; below: accept (the id is in ids, checked at open)
    prog.push_back(BPF_JUMP(BPF_JMP | BPF_JGE | BPF_K, opt.subsample_first, to(drop_at), to(accept_at)));
  }
  for (std::size_t i = 0; i < ids.size(); ++i) {
    prog.push_back(BPF_JUMP(BPF_JMP | BPF_JEQ | BPF_K, byte_swapped(ids[i]), to(accept_at), 0));
  }
  prog.push_back(BPF_STMT(BPF_RET | BPF_K, 0));       // drop
  prog.push_back(BPF_STMT(BPF_RET | BPF_K, 0xFFFFU));  // accept, whole datagram
  return prog;
}

}  // namespace

void to_datagram(const CanFrame& f, std::uint8_t (&out)[kUdpDatagramSize]) {
  std::memset(out, 0, sizeof out);
  out[0] = static_cast<std::uint8_t>(f.id & 0xFFU);
  out[1] = static_cast<std::uint8_t>((f.id >> 8U) & 0xFFU);
  out[2] = static_cast<std::uint8_t>((f.id >> 16U) & 0xFFU);
  out[3] = static_cast<std::uint8_t>((f.id >> 24U) & 0xFFU);
  const std::uint8_t len = f.len <= kFdMaxLen ? f.len : kFdMaxLen;
  out[4] = len;
  out[5] = f.fd ? static_cast<std::uint8_t>(kDatagramFlagFdf | kDatagramFlagBrs) : std::uint8_t{0};
  std::memcpy(out + 8, f.data, len);
}

bool from_datagram(const std::uint8_t* d, std::size_t n, CanFrame* out) { return from_datagram(d, n, out, nullptr); }

bool from_datagram(const std::uint8_t* d, std::size_t n, CanFrame* out, RxDropReason* why) {
  RxDropReason unused{};
  RxDropReason& reason = why != nullptr ? *why : unused;
  auto drop = [&reason](RxDropReason r) {
    reason = r;
    return false;
  };
  if (d == nullptr || out == nullptr || n != kUdpDatagramSize) return drop(RxDropReason::kWrongSize);
  CanFrame f{};
  f.id = static_cast<std::uint32_t>(d[0]) | (static_cast<std::uint32_t>(d[1]) << 8U) |
         (static_cast<std::uint32_t>(d[2]) << 16U) | (static_cast<std::uint32_t>(d[3]) << 24U);
  f.len = d[4];
  const std::uint8_t flags = d[5];
  f.fd = (flags & kDatagramFlagFdf) != 0U;
  if (f.fd) {
    if ((flags & ~(kDatagramFlagFdf | kDatagramFlagBrs | kDatagramFlagEsi)) != 0U) return drop(RxDropReason::kBadFlags);
  } else if (flags != 0U) {
    return drop(RxDropReason::kBadFlags);
  }
  if (d[6] != 0U || d[7] != 0U) return drop(RxDropReason::kReservedSet);
  if (!is_well_formed(f)) return drop(RxDropReason::kMalformedFrame);  // also rejects the RTR and error flags
  for (std::size_t i = 8U + f.len; i < kUdpDatagramSize; ++i) {
    if (d[i] != 0U) return drop(RxDropReason::kPaddingSet);
  }
  std::memcpy(f.data, d + 8, f.len);
  *out = f;
  return true;
}

std::unique_ptr<UdpBus> UdpBus::open(const UdpEndpoint& ep, const BusOptions& opt, std::string* error) {
  std::string dummy;
  std::string& err = error != nullptr ? *error : dummy;
  const std::string where = "udp:" + ep.host + ":" + std::to_string(ep.port);
  in_addr addr{};
  if (::inet_pton(AF_INET, ep.host.c_str(), &addr) != 1) {
    err = where + ": '" + ep.host + "' is not a dotted IPv4 address (e.g. 127.0.0.1)";
    return nullptr;
  }
  if (opt.receive_own) {
    err = where + ": receive_own is not supported by the UDP transport (it never echoes frames)";
    return nullptr;
  }
  for (std::uint16_t p : ep.peers) {
    if (p == 0U) {
      err = where + ": peer port 0 is not a destination";
      return nullptr;
    }
    if (ep.port != 0U && p == ep.port) {
      err = where + ": the local port is also listed as a peer (a bus does not receive its own frames)";
      return nullptr;
    }
  }
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    err = detail::errno_message(where + ": socket(AF_INET, SOCK_DGRAM)", errno);
    return nullptr;
  }
  const int on = 1;
  if (::setsockopt(fd, SOL_SOCKET, SO_TIMESTAMP, &on, sizeof on) != 0) {
    err = detail::errno_message(where + ": setsockopt(SO_TIMESTAMP)", errno);
    ::close(fd);
    return nullptr;
  }
  if (opt.filter_in_kernel && !opt.rx_ids.empty()) {
    if (opt.rx_ids.size() > kMaxKernelFilterIds) {
      err = where + ": a kernel filter takes at most " + std::to_string(kMaxKernelFilterIds) + " identifiers";
      ::close(fd);
      return nullptr;
    }
    if (opt.subsample_modulus != 0U &&
        (opt.subsample_first == 0U || std::find(opt.rx_ids.begin(), opt.rx_ids.end(), opt.subsample_id) == opt.rx_ids.end())) {
      err = where + ": a subsample needs its identifier among the received ones and at least one frame of each modulus";
      ::close(fd);
      return nullptr;
    }
    std::vector<sock_filter> prog = id_filter_program(opt.rx_ids, opt);
    sock_fprog fprog{static_cast<unsigned short>(prog.size()), prog.data()};
    if (::setsockopt(fd, SOL_SOCKET, SO_ATTACH_FILTER, &fprog, sizeof fprog) != 0) {
      err = detail::errno_message(where + ": setsockopt(SO_ATTACH_FILTER)", errno);
      ::close(fd);
      return nullptr;
    }
  }
  if (opt.rcvbuf_bytes > 0) {
    (void)::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &opt.rcvbuf_bytes, sizeof opt.rcvbuf_bytes);  // best effort
  }
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_addr = addr;
  sa.sin_port = htons(ep.port);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&sa), sizeof sa) != 0) {
    const int e = errno;
    ::close(fd);
    err = detail::errno_message(where + ": bind", e);
    if (e == EADDRINUSE) err += " (another process, or another bus, already has this port)";
    return nullptr;
  }
  socklen_t sl = sizeof sa;
  if (::getsockname(fd, reinterpret_cast<sockaddr*>(&sa), &sl) != 0) {
    err = detail::errno_message(where + ": getsockname", errno);
    ::close(fd);
    return nullptr;
  }
  if (ep.spin_us > kMaxUdpSpinUs) {
    ::close(fd);
    err = where + ": spin " + std::to_string(ep.spin_us) + " us is above " + std::to_string(kMaxUdpSpinUs) + " us";
    return nullptr;
  }
  std::unique_ptr<UdpBus> bus(new UdpBus(fd, addr.s_addr, ntohs(sa.sin_port), ep.host, opt.rx_ids,
                                         static_cast<std::int64_t>(ep.spin_us) * 1000));
  for (std::uint16_t p : ep.peers) {
    if (!bus->add_peer(p)) {
      err = where + ": " + bus->last_error();
      return nullptr;
    }
  }
  return bus;
}

UdpBus::UdpBus(int fd, std::uint32_t addr_be, std::uint16_t port, const std::string& host,
               std::vector<std::uint32_t> rx_ids, std::int64_t spin_ns)
    : fd_(fd), addr_be_(addr_be), port_(port), host_(host), rx_ids_(std::move(rx_ids)), spin_ns_(spin_ns) {
  std::sort(rx_ids_.begin(), rx_ids_.end());
  update_name();
}

UdpBus::~UdpBus() { ::close(fd_); }

void UdpBus::update_name() {
  name_ = "udp:" + host_ + ":" + std::to_string(port_);
  for (std::size_t i = 0; i < peers_.size(); ++i) name_ += (i == 0 ? ":" : ",") + std::to_string(peers_[i]);
}

bool UdpBus::add_peer(std::uint16_t port) {
  if (port == 0U || port == port_) {
    error_ = port == 0U ? "peer port 0 is not a destination"
                        : "peer port " + std::to_string(port) + " is this bus's own port";
    return false;
  }
  if (std::find(peers_.begin(), peers_.end(), port) == peers_.end()) peers_.push_back(port);
  update_name();
  return true;
}

int UdpBus::receive_buffer_bytes() const {
  int v = 0;
  socklen_t l = sizeof v;
  return ::getsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &v, &l) == 0 ? v : -1;
}

bool UdpBus::accepted(std::uint32_t id) const {
  return rx_ids_.empty() || std::binary_search(rx_ids_.begin(), rx_ids_.end(), id);
}

bool UdpBus::send(const CanFrame& frame) {
  if (!is_well_formed(frame)) {
    error_ = name_ + ": send: malformed frame (identifier, length or kind)";
    ++stats_.tx_errors;
    return false;
  }
  if (peers_.empty()) {
    error_ = name_ + ": send: no peer port (listen-only bus; give udp:HOST:PORT:PEERPORT)";
    ++stats_.tx_errors;
    return false;
  }
  std::uint8_t d[kUdpDatagramSize];
  to_datagram(frame, d);
  // One sendmmsg for every peer: one system call per frame however many listen.
  constexpr std::size_t kMaxPeersPerCall = 16;
  bool ok = true;
  for (std::size_t first = 0; first < peers_.size(); first += kMaxPeersPerCall) {
    const std::size_t count = std::min(kMaxPeersPerCall, peers_.size() - first);
    sockaddr_in sa[kMaxPeersPerCall];
    iovec iov{d, sizeof d};
    mmsghdr msgs[kMaxPeersPerCall];
    for (std::size_t i = 0; i < count; ++i) {
      sa[i] = sockaddr_in{};
      sa[i].sin_family = AF_INET;
      sa[i].sin_addr.s_addr = addr_be_;
      sa[i].sin_port = htons(peers_[first + i]);
      msgs[i] = mmsghdr{};
      msgs[i].msg_hdr.msg_name = &sa[i];
      msgs[i].msg_hdr.msg_namelen = sizeof sa[i];
      msgs[i].msg_hdr.msg_iov = &iov;
      msgs[i].msg_hdr.msg_iovlen = 1;
    }
    std::size_t done = 0;
    while (done < count) {
      const int n = ::sendmmsg(fd_, msgs + done, static_cast<unsigned>(count - done), MSG_DONTWAIT);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        // ECONNREFUSED cannot happen on an unconnected socket; EAGAIN means our own
        // send buffer is full (the datagram is lost, as on an overloaded bus). The
        // peers after this one are still tried.
        error_ = n < 0 ? detail::errno_message(name_ + ": sendmmsg to port " + std::to_string(peers_[first + done]), errno)
                       : name_ + ": sendmmsg: nothing sent to port " + std::to_string(peers_[first + done]);
        ok = false;
        ++done;
        continue;
      }
      for (int i = 0; i < n; ++i) {
        if (msgs[done + static_cast<std::size_t>(i)].msg_len != sizeof d) {
          error_ = name_ + ": sendmmsg: short datagram to port " + std::to_string(peers_[first + done + static_cast<std::size_t>(i)]);
          ok = false;
        }
      }
      done += static_cast<std::size_t>(n);
    }
  }
  if (ok) {
    ++stats_.tx_frames;
  } else {
    ++stats_.tx_errors;
  }
  return ok;
}

int UdpBus::receive(CanFrame* out, int max, int timeout_us, std::int64_t* stamps_ns) {
  if (out == nullptr || max <= 0) return 0;
  const std::int64_t deadline = timeout_us == 0 ? 0 : detail::deadline_after_us(timeout_us);
  std::int64_t spin_until = -1;  // set at the first empty read
  constexpr int kBatch = 32;
  std::uint8_t d[kBatch][kUdpDatagramSize + 1];  // one more: an oversize datagram shows as such
  iovec iov[kBatch];
  alignas(cmsghdr) unsigned char control[kBatch][detail::kStampControlSize];
  mmsghdr msgs[kBatch];
  int n = 0;
  if (drained_ && timeout_us != 0 && spin_ns_ == 0) {
    // The last read emptied the queue, so a read now would almost always find
    // nothing (in lockstep the answer is not there yet): sleep first, read once
    // it is there, two system calls instead of three.
    const int w = detail::wait_fd(fd_, POLLIN, deadline);
    if (w == 0) return 0;
    if (w < 0) {
      error_ = detail::errno_message(name_ + ": ppoll", errno);
      return -1;
    }
  }
  while (n < max) {
    const int want = std::min(kBatch, max - n);
    for (int i = 0; i < want; ++i) {
      iov[i] = iovec{d[i], sizeof d[i]};
      msgs[i] = mmsghdr{};
      msgs[i].msg_hdr.msg_iov = &iov[i];
      msgs[i].msg_hdr.msg_iovlen = 1;
      msgs[i].msg_hdr.msg_control = control[i];
      msgs[i].msg_hdr.msg_controllen = sizeof control[i];
    }
    const int got = ::recvmmsg(fd_, msgs, static_cast<unsigned>(want), MSG_DONTWAIT, nullptr);
    if (got < 0) {
      if (errno == EINTR) continue;
      if (errno == EAGAIN || errno == EWOULDBLOCK) {
        drained_ = true;
        if (n > 0 || timeout_us == 0) break;
        if (spin_ns_ > 0) {
          const std::int64_t now = detail::monotonic_ns();
          if (spin_until < 0) spin_until = deadline < 0 ? now + spin_ns_ : std::min(now + spin_ns_, deadline);
          if (now < spin_until) {  // the peer's answer is usually microseconds away
            ::sched_yield();       // but give the core to whoever else is ready (the peer, on a busy host)
            continue;
          }
        }
        const int w = detail::wait_fd(fd_, POLLIN, deadline);
        if (w == 0) break;
        if (w < 0) {
          error_ = detail::errno_message(name_ + ": ppoll", errno);
          return -1;
        }
        continue;
      }
      error_ = detail::errno_message(name_ + ": recvmmsg", errno);
      return n > 0 ? n : -1;
    }
    for (int i = 0; i < got; ++i) {
      msghdr& msg = msgs[i].msg_hdr;
      CanFrame f{};
      RxDropReason why = RxDropReason::kWrongSize;  // MSG_TRUNC: longer than one frame
      if ((msg.msg_flags & MSG_TRUNC) != 0 || !from_datagram(d[i], static_cast<std::size_t>(msgs[i].msg_len), &f, &why)) {
        ++stats_.rx_dropped;
        ++stats_.rx_dropped_by[static_cast<unsigned>(why)];
        continue;
      }
      if (!accepted(f.id)) {
        ++stats_.rx_filtered;
        continue;
      }
      out[n] = f;
      if (stamps_ns != nullptr) stamps_ns[n] = detail::stamp_from_cmsg(msg);
      ++stats_.rx_frames;
      ++n;
    }
    drained_ = got < want;
    if (got < want && n > 0) break;  // the queue is empty now: no second system call to find that out
  }
  return n;
}

}  // namespace fuelpump::hal
