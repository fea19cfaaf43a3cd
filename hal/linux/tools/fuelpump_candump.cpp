// fuelpump-candump: candump -L for any transport make_bus() opens.
//
//   fuelpump-candump BUS [-n COUNT] [-T TIMEOUT_MS] [--iface NAME] [--ready-file PATH]
//                        [--id HEX]...
//
//   BUS          socketcan:IFACE | udp:HOST:PORT[:PEERPORT...] (listen-only is enough)
//   -n COUNT     stop after COUNT frames (default: run until the timeout or forever)
//   -T MS        stop when no frame arrived for MS milliseconds (default: never)
//   --iface NAME interface column of the log (default: the SocketCAN interface, or
//                "vcan0" for UDP, so logs of both transports look the same)
//   --ready-file PATH  created once the bus is open (so a script can start senders)
//   --id HEX     receive only these identifiers (repeatable)
// Prints one candump -L line per frame to stdout (kernel time stamps) and exits 0;
// 1 on a bus error, 2 on bad usage. For a UDP bus, the senders must list its port
// among their peers (see hal/README.md).
#include <cstdio>
#include <cstdlib>
#include <string>

#include "fuelpump/hal/bus_factory.hpp"
#include "fuelpump/hal/candump_log.hpp"

namespace fh = fuelpump::hal;

int main(int argc, char** argv) {
  std::string spec, iface, ready;
  long count = -1, timeout_ms = -1;
  fh::BusOptions opt;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> const char* { return i + 1 < argc ? argv[++i] : nullptr; };
    const char* v = nullptr;
    if (a == "-n" && (v = value()) != nullptr) {
      count = std::strtol(v, nullptr, 10);
    } else if (a == "-T" && (v = value()) != nullptr) {
      timeout_ms = std::strtol(v, nullptr, 10);
    } else if (a == "--iface" && (v = value()) != nullptr) {
      iface = v;
    } else if (a == "--ready-file" && (v = value()) != nullptr) {
      ready = v;
    } else if (a == "--id" && (v = value()) != nullptr) {
      opt.rx_ids.push_back(static_cast<std::uint32_t>(std::strtoul(v, nullptr, 16)));
    } else if (spec.empty() && !a.empty() && a[0] != '-') {
      spec = a;
    } else {
      std::fprintf(stderr,
                   "usage: fuelpump-candump BUS [-n COUNT] [-T TIMEOUT_MS] [--iface NAME] [--ready-file PATH] "
                   "[--id HEX]...\n  BUS: %s\n",
                   fh::kBusSpecSyntax);
      return 2;
    }
  }
  if (spec.empty()) {
    std::fprintf(stderr, "fuelpump-candump: no bus given (%s)\n", fh::kBusSpecSyntax);
    return 2;
  }
  fh::BusOpenResult r = fh::make_bus(spec, opt);
  if (!r) {
    std::fprintf(stderr, "fuelpump-candump: %s\n", r.error.c_str());
    return 1;
  }
  if (iface.empty()) iface = spec.compare(0, 10, "socketcan:") == 0 ? spec.substr(10) : "vcan0";
  if (!ready.empty()) {
    std::FILE* f = std::fopen(ready.c_str(), "w");
    if (f != nullptr) std::fclose(f);
  }
  fh::CandumpWriter out(stdout, iface);
  const int wait_us = timeout_ms < 0 ? -1 : static_cast<int>(timeout_ms * 1000);
  long seen = 0;
  fh::CanFrame frames[64];
  std::int64_t stamps[64];
  while (count < 0 || seen < count) {
    const long want = count < 0 ? 64 : (count - seen < 64 ? count - seen : 64);
    const int n = r.bus->receive(frames, static_cast<int>(want), wait_us, stamps);
    if (n < 0) {
      std::fprintf(stderr, "fuelpump-candump: %s\n", r.bus->last_error());
      return 1;
    }
    if (n == 0) break;  // timeout
    for (int i = 0; i < n; ++i) (void)out.write(frames[i], stamps[i]);
    out.flush();
    seen += n;
  }
  return 0;
}
