// fuelpump-frame: one command frame in cansend syntax (ID#HEX), so an engineer
// can drive the firmware from can-utils:
//   cansend vcan0 $(fuelpump-frame control --enable 1 --controller pasmc --counter 0)
//   cansend vcan0 $(fuelpump-frame fuel --flow-lpm 35 --counter 0)
// --corrupt flips one bit of the CRC byte (the firmware must reject the frame).
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "fuelpump/cli/cli.hpp"
#include "fuelpump/protocol/codec.hpp"
#include "fuelpump/protocol/messages.hpp"

namespace pr = fuelpump::protocol;

namespace {

// The raw value of a scaled signal from the decimal as typed: raw = (phys -
// offset) / factor, rounded half away from zero (hal/protocol/README.md), done
// on the digits, so 12.3455 at 0.001 is 12346 (the float32 12.3455 is below the
// half and would give 12345). Plain or exponent notation; the factor must be a
// power of ten and the offset 0, as for every scaled signal fuelpump-frame sends.
// Empty on success, else why not.
std::string decimal_to_raw(const std::string& text, const pr::SignalDef& s, std::int64_t& raw) {
  int decimals = -1;
  for (int k = 0; k <= 9; ++k) {
    const double scaled = s.factor * std::pow(10.0, k);
    if (std::fabs(scaled - 1.0) < 1e-9) decimals = k;
  }
  if (decimals < 0 || s.offset != 0.0) return "signal " + std::string(s.name) + " is not a decimal scale";
  std::size_t i = 0;
  bool negative = false;
  if (i < text.size() && (text[i] == '+' || text[i] == '-')) negative = text[i++] == '-';
  std::string digits;  // mantissa digits, without the point
  int point = -1;      // digits before the point
  for (; i < text.size() && (std::isdigit(static_cast<unsigned char>(text[i])) || text[i] == '.'); ++i) {
    if (text[i] == '.') {
      if (point >= 0) return "'" + text + "' is not a number";
      point = static_cast<int>(digits.size());
    } else {
      digits += text[i];
    }
  }
  if (digits.empty()) return "'" + text + "' is not a number";
  if (point < 0) point = static_cast<int>(digits.size());
  long exponent = 0;
  if (i < text.size() && (text[i] == 'e' || text[i] == 'E')) {
    const std::string e = text.substr(i + 1);
    char* end = nullptr;
    errno = 0;
    exponent = std::strtol(e.c_str(), &end, 10);
    if (e.empty() || *end != '\0' || errno == ERANGE || exponent < -1000 || exponent > 1000) {
      return "'" + text + "' is not a number";
    }
    i = text.size();
  }
  if (i != text.size()) return "'" + text + "' is not a number";
  // raw = 0.digits x 10^keep: the first `keep` digits (zeros beyond the last) are
  // the integer, the next one rounds half away from zero.
  const long keep = point + exponent + decimals;
  const std::string range = "outside the DBC range [" + CLI::detail::to_string(s.min) + ", " +
                            CLI::detail::to_string(s.max) + "] " + s.unit;
  std::uint64_t v = 0;
  for (long k = 0; k < keep; ++k) {
    const int d = k < static_cast<long>(digits.size()) ? digits[static_cast<std::size_t>(k)] - '0' : 0;
    if (v > 1'000'000'000'000ULL) return "'" + text + "' is " + range;  // far beyond any signal; no overflow
    v = v * 10U + static_cast<unsigned>(d);
  }
  if (keep >= 0 && keep < static_cast<long>(digits.size()) && digits[static_cast<std::size_t>(keep)] >= '5') ++v;
  raw = negative ? -static_cast<std::int64_t>(v) : static_cast<std::int64_t>(v);
  if (raw < std::llround((s.min - s.offset) / s.factor) || raw > std::llround((s.max - s.offset) / s.factor)) {
    return "'" + text + "' is " + range;
  }
  return std::string();
}

// A CLI11 check of the same rule (the raw value is computed again after parsing).
CLI::Validator decimal_signal(const pr::SignalDef& s) {
  return CLI::Validator(
      [&s](std::string& text) -> std::string {
        std::int64_t raw = 0;
        return decimal_to_raw(text, s, raw);
      },
      "DECIMAL", "DECIMAL_SIGNAL");
}

}  // namespace

int main(int argc, char** argv) {
  const pr::SignalDef& flow_sig = pr::kFuelCommandDef.signals[pr::sig::kFuelFlowDemand];
  const pr::SignalDef& horizon_sig = pr::kFuelCommandDef.signals[pr::sig::kFuelHorizon];
  CLI::App app{"One command frame in cansend syntax (ID#HEX).", "fuelpump-frame"};
  app.require_subcommand(1);
  std::string flow_text, horizon_text = "2", controller = "pasmc", enable = "1", lockstep = "0";
  int counter = 0;
  bool corrupt = false;
  CLI::App* fuel = app.add_subcommand("fuel", "FuelCommand: the demanded flow");
  fuel->add_option("--flow-lpm", flow_text, "demanded flow, L/min (0.001 steps, the decimal rounded as typed)")
      ->required()
      ->check(decimal_signal(flow_sig));
  fuel->add_option("--horizon-ms", horizon_text, "preview horizon l_y, ms (0.1 steps; default 2)")
      ->check(decimal_signal(horizon_sig));
  CLI::App* control = app.add_subcommand("control", "DriveControl: enable, controller, lockstep");
  control->add_option("--enable", enable, "0 or 1 (default 1)")->check(CLI::IsMember({"0", "1"}));
  control->add_option("--controller", controller, "pi, smc or pasmc (default pasmc)")
      ->check(CLI::IsMember({"pi", "smc", "pasmc"}));
  control->add_option("--lockstep", lockstep, "0 or 1 (default 0)")->check(CLI::IsMember({"0", "1"}));
  for (CLI::App* sub : {fuel, control}) {
    sub->add_option("--counter", counter, "E2E alive counter 0..14 (default 0)")->check(CLI::Range(0, 14));
    sub->add_flag("--corrupt", corrupt, "flip one bit of the CRC byte (the firmware must reject the frame)");
  }
  if (const int rc = fuelpump::cli::parse(app, argc, argv); rc >= 0) return rc;

  fuelpump::hal::CanFrame f{};
  const auto c = static_cast<std::uint8_t>(counter);
  if (fuel->parsed()) {
    std::int64_t flow_raw = 0, horizon_raw = 0;
    (void)decimal_to_raw(flow_text, flow_sig, flow_raw);  // checked by the parser
    (void)decimal_to_raw(horizon_text, horizon_sig, horizon_raw);
    // A float32 of raw x factor rounds back to raw (|error| < 0.01 raw steps here).
    pr::FuelCommand m{};
    m.flow_lpm = static_cast<float>(static_cast<double>(flow_raw) * flow_sig.factor);
    m.horizon_ms = static_cast<float>(static_cast<double>(horizon_raw) * horizon_sig.factor);
    if (!pr::encode(m, c, f) ||
        static_cast<std::int64_t>(pr::get_bits(f.data, flow_sig.start_bit, flow_sig.length)) != flow_raw ||
        static_cast<std::int64_t>(pr::get_bits(f.data, horizon_sig.start_bit, horizon_sig.length)) != horizon_raw) {
      std::fprintf(stderr, "fuelpump-frame: internal error: the frame does not carry the raw values\n");
      return 1;
    }
  } else {
    pr::DriveControl d{};
    d.enable = enable == "1";
    d.controller = controller == "pi" ? pr::Controller::kPi
                                      : (controller == "smc" ? pr::Controller::kSmc : pr::Controller::kPasmc);
    d.lockstep = lockstep == "1";
    if (!pr::encode(d, c, f)) {
      std::fprintf(stderr, "fuelpump-frame: internal error: DriveControl out of the DBC range\n");
      return 1;
    }
  }
  if (corrupt) f.data[0] ^= 0x01U;
  std::printf("%03X#", static_cast<unsigned>(f.id));
  for (unsigned i = 0; i < f.len; ++i) std::printf("%02X", f.data[i]);
  std::printf("\n");
  return 0;
}
