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
//   (HEX: 11-bit, or 29-bit when above 7FF or written with 8 digits)
// Prints one candump -L line per frame to stdout (kernel time stamps) and exits 0;
// 1 on a bus error, 2 on bad usage. For a UDP bus, the senders must list its port
// among their peers (see hal/README.md).
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>

#include "fuelpump/cli/cli.hpp"
#include "fuelpump/hal/bus_factory.hpp"
#include "fuelpump/hal/candump_log.hpp"

namespace fh = fuelpump::hal;

namespace {

// Receive timeouts are int microseconds: the longest -T that fits.
constexpr long kMaxTimeoutMs = 2'147'483;

// A CAN identifier in hex ("123", "0x123"): 11-bit, or 29-bit (stored with
// kCanEffFlag, as the bus reports it) when above 0x7FF or written with 8 digits.
CLI::Validator can_id_hex() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        std::string digits = text;
        if (digits.size() > 2 && digits[0] == '0' && (digits[1] == 'x' || digits[1] == 'X')) digits.erase(0, 2);
        if (digits.empty() || digits.size() > 8 ||
            digits.find_first_not_of("0123456789abcdefABCDEF") != std::string::npos) {
          return "'" + text + "' is not a hexadecimal CAN identifier";
        }
        const unsigned long v = std::strtoul(digits.c_str(), nullptr, 16);
        if (v > 0x1FFFFFFFUL) return "'" + text + "' is above the 29-bit maximum 1FFFFFFF";
        std::uint32_t id = static_cast<std::uint32_t>(v);
        if (v > 0x7FFUL || digits.size() == 8) id |= fh::kCanEffFlag;
        text = std::to_string(id);
        return std::string();
      },
      "HEX", "CAN_ID");
}

}  // namespace

int main(int argc, char** argv) {
  std::string spec, iface, ready;
  long count = -1, timeout_ms = -1;
  fh::BusOptions opt;
  CLI::App app{std::string("candump -L for any transport make_bus() opens.\n  BUS: ") + fh::kBusSpecSyntax,
               "fuelpump-candump"};
  app.add_option("bus", spec, "the bus to listen on (listen-only is enough)");
  app.add_option("-n", count, "stop after COUNT frames (default: run until the timeout or forever)")
      ->check(CLI::Range(0L, std::numeric_limits<long>::max()));
  app.add_option("-T", timeout_ms, "stop when no frame arrived for MS milliseconds (default: never)")
      ->check(CLI::Range(0L, kMaxTimeoutMs));
  app.add_option("--iface", iface, "interface column of the log (default: the SocketCAN interface, or vcan0)");
  app.add_option("--ready-file", ready, "created once the bus is open (so a script can start senders)");
  app.add_option("--id", opt.rx_ids, "receive only these identifiers (repeatable)")->transform(can_id_hex());
  if (const int rc = fuelpump::cli::parse(app, argc, argv); rc >= 0) return rc;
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
    if (f == nullptr || std::fclose(f) != 0) {
      std::fprintf(stderr, "fuelpump-candump: --ready-file: cannot create %s\n", ready.c_str());
      return 1;
    }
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
