// fuelpump-frame: one command frame in cansend syntax (ID#HEX), so an engineer
// can drive the firmware from can-utils:
//   cansend vcan0 $(fuelpump-frame control --enable 1 --controller pasmc --counter 0)
//   cansend vcan0 $(fuelpump-frame fuel --flow-lpm 35 --counter 0)
// --corrupt flips one bit of the CRC byte (the firmware must reject the frame).
#include <cstdio>
#include <cstdlib>
#include <string>

#include "fcc_link.hpp"
#include "fuelpump/protocol/codec.hpp"

namespace pr = fuelpump::protocol;

namespace {
int bad(const std::string& why) {
  std::fprintf(stderr,
               "fuelpump-frame: %s\nusage: fuelpump-frame fuel --flow-lpm X [--horizon-ms H] [--counter N] "
               "[--corrupt]\n       fuelpump-frame control [--enable 0|1] [--controller pi|smc|pasmc] "
               "[--lockstep 0|1] [--counter N] [--corrupt]\n",
               why.c_str());
  return 2;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return bad("which frame: fuel or control");
  const std::string kind = argv[1];
  double flow_lpm = -1.0, horizon_ms = 2.0;
  long counter = 0;
  bool enable = true, lockstep = false, corrupt = false;
  pr::Controller ctrl = pr::Controller::kPasmc;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--corrupt") {
      corrupt = true;
      continue;
    }
    if (i + 1 >= argc) return bad(a + " needs a value");
    const std::string v = argv[++i];
    char* end = nullptr;
    const double x = std::strtod(v.c_str(), &end);
    const bool number = !v.empty() && *end == '\0';
    if (a == "--flow-lpm" && number) flow_lpm = x;
    else if (a == "--horizon-ms" && number) horizon_ms = x;
    else if (a == "--counter" && number && x >= 0 && x <= 14) counter = static_cast<long>(x);
    else if (a == "--enable" && (v == "0" || v == "1")) enable = v == "1";
    else if (a == "--lockstep" && (v == "0" || v == "1")) lockstep = v == "1";
    else if (a == "--controller" && v == "pi") ctrl = pr::Controller::kPi;
    else if (a == "--controller" && v == "smc") ctrl = pr::Controller::kSmc;
    else if (a == "--controller" && v == "pasmc") ctrl = pr::Controller::kPasmc;
    else return bad("bad option or value: " + a + " " + v);
  }
  fuelpump::hal::CanFrame f{};
  const auto c = static_cast<std::uint8_t>(counter);
  if (kind == "fuel") {
    if (flow_lpm < 0.0) return bad("fuel needs --flow-lpm");
    if (!pr::encode(fuelpump::hil::fuel_command_for(flow_lpm * fuelpump::hal::kM3sPerLpm, horizon_ms * 1e-3), c, f)) {
      return bad("value out of the DBC range");
    }
  } else if (kind == "control") {
    pr::DriveControl d{};
    d.enable = enable;
    d.controller = ctrl;
    d.lockstep = lockstep;
    if (!pr::encode(d, c, f)) return bad("value out of the DBC range");
  } else {
    return bad("unknown frame '" + kind + "'");
  }
  if (corrupt) f.data[0] ^= 0x01U;
  std::printf("%03X#", static_cast<unsigned>(f.id));
  for (unsigned i = 0; i < f.len; ++i) std::printf("%02X", f.data[i]);
  std::printf("\n");
  return 0;
}
