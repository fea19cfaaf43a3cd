#pragma once
// SocketCAN transport (Linux raw CAN socket). Every host SocketCAN call of the
// project lives in hal/linux/socketcan_bus.cpp.
//
//   socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK, CAN_RAW), CAN_RAW_FD_FRAMES on (classic
//   and FD frames on one socket), CAN_RAW_FILTER for BusOptions::rx_ids (exact
//   11-bit / 29-bit ids, data frames only), CAN_RAW_RECV_OWN_MSGS as
//   BusOptions::receive_own (default off), SO_TIMESTAMP kernel receive stamps, and
//   ppoll() for the receive timeout. FD frames are sent with CANFD_BRS.
//   CAN error frames and remote frames are never delivered.
#include <cstdint>
#include <memory>
#include <string>

#include "fuelpump/hal/bus.hpp"
#include "fuelpump/hal/bus_options.hpp"

namespace fuelpump::hal {

class SocketCanBus final : public Bus {
 public:
  // nullptr on failure, with the reason in *error. If the kernel refuses AF_CAN the
  // message says so and suggests the UDP transport.
  static std::unique_ptr<SocketCanBus> open(const std::string& iface, const BusOptions& opt, std::string* error);
  ~SocketCanBus() override;

  using Bus::receive;
  bool send(const CanFrame& frame) override;
  int receive(CanFrame* out, int max, int timeout_us, std::int64_t* stamps_ns) override;
  const char* name() const override { return iface_.c_str(); }
  const char* last_error() const override { return error_.c_str(); }
  BusStats stats() const override { return stats_; }

  int mtu() const { return mtu_; }             // 72: CAN FD capable; 16: classic only
  bool fd_capable() const { return mtu_ >= 72; }
  int native_handle() const { return fd_; }

 private:
  SocketCanBus(int fd, std::string iface, int mtu, int send_timeout_us);
  bool fail(const char* what);

  int fd_;
  std::string iface_;
  int mtu_;
  int send_timeout_us_;
  std::string error_;
  BusStats stats_{};
};

// Whether this kernel lets us open a raw CAN socket. false with the reason in *why
// (e.g. "Address family not supported by protocol") otherwise.
bool socketcan_available(std::string* why);

}  // namespace fuelpump::hal
