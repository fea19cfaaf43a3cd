// hil_fault_check: one fault scenario's HIL run (tools/hil's bus.log, every frame
// the firmware sent and received) against the same scenario in process
// (run_closed_loop, the one application on the in-process board):
//   - detection: the first TelemetryFaults (0x303) frame on the bus whose
//     FaultFlags carry BIT, placed at the step that sent it (for a stop the
//     SensorFrame the next PwmCommand answers, else the one the previous
//     answered); a stop sends it on the very step that stops (same frame as in
//     process), a carry-on fault with the next 10 ms telemetry (within 200 frames);
//     the detection time from the fault's at_s within --max-detect-ms;
//   - reaction and recovery: the PwmCommand enable of every SensorFrame on the
//     bus equals the in-process run's period by period (stop = PWM off from the
//     detection on; latched = never on again; self = on again by itself;
//     carry_on = never off);
//   - every SensorFrame answered exactly once.
// --recovery self (a stop that clears by itself, e.g. the bus back in range):
// the periods are compared up to the restart only. The restart needs a new
// DriveControl (a safe stop forgets the commands), and in lockstep a stopped
// drive steps each SensorFrame without waiting for the engine controller's
// frames of that period: whether the DriveControl the engine controller sends
// on the same SensorFrame counts is a race between two UDP senders. So the
// restart is checked to happen over the bus, and both restart times are printed.
// Exit 0 when all hold, 1 with the first difference, 2 on a bad input.
//   hil_fault_check --scenario F --bus-log FILE --bit HEX --reaction stop|carry_on
//                   --recovery latched|self|none --max-detect-ms X [--arith float|fixed]
//                   [--overspeed-rpm N]   (the firmware's trip as tools/hil --overspeed-rpm set it)
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "closed_loop.hpp"
#include "fuelpump/app/firmware_app.hpp"
#include "fuelpump/cli/cli.hpp"
#include "fuelpump/hal/candump_log.hpp"
#include "fuelpump/protocol/codec.hpp"

namespace fs = fuelpump::sim;
namespace pr = fuelpump::protocol;

namespace {

constexpr double kPwmPeriod_s = 1.0 / 20000.0;
constexpr std::uint64_t kTelemetryEveryFrames = 200;  // TelemetryFaults every 10 ms

struct InProcess {
  std::vector<bool> enabled;      // per period: the duties were on
  std::int64_t detected = -1;     // first period whose fault flags carry the bit
  std::int64_t speed_over = -1;   // the period in which the true rotor speed passes the overspeed trip
};

InProcess run_in_process(const fs::Scenario& sc, std::uint32_t bit, fuelpump::app::Arith arith, double overspeed_rpm) {
  InProcess ip;
  fs::RunOptions opt;
  opt.arith = arith;
  if (overspeed_rpm > 0.0) opt.overspeed_rad_s = fuelpump::app::rad_s_from_rpm(overspeed_rpm);
  const double trip = static_cast<double>(opt.overspeed_rad_s);
  opt.keep_rows = false;
  opt.on_period = [&](const fuelpump::app::FirmwareApp& fw, const fuelpump::plant::Plant& plant) {
    const auto k = static_cast<std::int64_t>(ip.enabled.size());
    // the first sample beyond the trip is k: the rotor passed it during period k - 1
    if (ip.speed_over < 0 && std::abs(plant.state().omega_m_rad_s) > trip) ip.speed_over = k > 0 ? k - 1 : 0;
    if (ip.detected < 0 && (fw.fault_flags() & bit) != 0U) ip.detected = k;
    ip.enabled.push_back(fw.last_step_ran());
  };
  (void)fs::run_closed_loop(sc, opt);
  return ip;
}

struct OnBus {
  std::map<std::uint32_t, bool> enabled;  // sensor counter -> PwmCommand enable
  std::uint64_t answers = 0, repeated_answers = 0, sensor_frames = 0;
  // The first TelemetryFaults with the bit, placed by the firmware's own answers
  // (its sends are logged in send order; a received SensorFrame's stamp may fall
  // between two sends): the PwmCommand sent before it and the one sent after it.
  std::int64_t answer_before = -1, answer_after = -1;
  std::int64_t telemetry_at = -1;        // the step that sent it (see main)
  std::uint32_t telemetry_word = 0;      // that frame's FaultFlags
  bool seen = false;
};

bool read_bus_log(const std::string& path, std::uint32_t bit, OnBus& b, std::string& err) {
  std::ifstream in(path);
  if (!in) {
    err = path + ": cannot open";
    return false;
  }
  std::string line;
  std::size_t n = 0;
  std::int64_t last_answer = -1;
  while (std::getline(in, line)) {
    ++n;
    fuelpump::hal::CandumpRecord r;
    std::string why;
    if (!fuelpump::hal::parse_candump_line(line, &r, &why)) {
      err = path + ":" + std::to_string(n) + ": " + why;
      return false;
    }
    if (r.frame.id == pr::kIdSensorFrame) {
      pr::SensorFrame s{};
      if (pr::decode(r.frame, s) != pr::RxStatus::kOk) continue;  // the firmware refused it too
      ++b.sensor_frames;
    } else if (r.frame.id == pr::kIdPwmCommand) {
      pr::PwmCommand p{};
      if (pr::decode(r.frame, p) != pr::RxStatus::kOk) {
        err = path + ":" + std::to_string(n) + ": a PwmCommand the firmware sent does not decode";
        return false;
      }
      ++b.answers;
      if (!b.enabled.emplace(p.sensor_counter, p.enable).second) ++b.repeated_answers;
      if (b.seen && b.answer_after < 0) b.answer_after = p.sensor_counter;
      last_answer = p.sensor_counter;
    } else if (r.frame.id == pr::kIdTelemetryFaults) {
      pr::TelemetryFaults tf{};
      if (pr::decode(r.frame, tf) != pr::RxStatus::kOk) {
        err = path + ":" + std::to_string(n) + ": a TelemetryFaults frame does not decode";
        return false;
      }
      if (!b.seen && (tf.fault_flags & bit) != 0U) {
        b.seen = true;
        b.answer_before = last_answer;
        b.telemetry_word = tf.fault_flags;
      }
    }
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  std::string scenario_file, bus_log, bit_text, reaction, recovery;
  double max_detect_ms = 0.0;
  CLI::App app{"A fault scenario's HIL bus log against the same run in process.", "hil_fault_check"};
  app.add_option("--scenario", scenario_file, "scenario file (TOML) with [[faults]]")->required()->check(CLI::ExistingFile);
  app.add_option("--bus-log", bus_log, "tools/hil's bus.log")->required()->check(CLI::ExistingFile);
  app.add_option("--bit", bit_text, "the fault flag expected (hex, e.g. 0x800)")->required();
  app.add_option("--reaction", reaction, "stop or carry_on")->required()->check(CLI::IsMember({"stop", "carry_on"}));
  app.add_option("--recovery", recovery, "latched, self or none")->required()->check(CLI::IsMember({"latched", "self", "none"}));
  app.add_option("--max-detect-ms", max_detect_ms, "the fault table's detection time")->required()->check(
      fuelpump::cli::finite_range(0.0, 1000.0));
  std::string arith = "float";
  app.add_option("--arith", arith, "the firmware core's arithmetic of the HIL run: float (default) or fixed")
      ->check(CLI::IsMember({"float", "fixed"}));
  double overspeed_rpm = 0.0;
  app.add_option("--overspeed-rpm", overspeed_rpm, "the HIL firmware's overspeed trip (tools/hil --overspeed-rpm)")
      ->check(fuelpump::cli::finite_range(100.0, 20000.0));
  bool realtime = false;
  app.add_flag("--realtime", realtime,
               "a real-time run: no period-by-period comparison (the firmware may skip frames); on the bus alone: "
               "the TelemetryFaults frame after the fault within --max-detect-ms, the PWM after it as the reaction "
               "says (stop: never on again, carry_on: never off)");
  if (const int rc = fuelpump::cli::parse(app, argc, argv); rc >= 0) return rc;
  char* end = nullptr;
  const unsigned long bit_ul = std::strtoul(bit_text.c_str(), &end, 16);
  if (bit_text.empty() || *end != '\0' || bit_ul == 0UL || (bit_ul & (bit_ul - 1UL)) != 0UL || bit_ul > 0xFFFFFFFFUL) {
    std::fprintf(stderr, "hil_fault_check: --bit '%s' is not one fault flag in hex\n", bit_text.c_str());
    return 2;
  }
  const auto bit = static_cast<std::uint32_t>(bit_ul);
  fs::Scenario sc;
  try {
    sc = fs::load_scenario(scenario_file);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hil_fault_check: %s\n", e.what());
    return 2;
  }
  const fuelpump::app::Arith core_arith = arith == "fixed" ? fuelpump::app::Arith::kFixed : fuelpump::app::Arith::kFloat;
  std::optional<InProcess> in_process;
  std::int64_t fault_frame = 0;
  if (!sc.faults.empty()) {
    double at_s = sc.faults.front().at_s;
    for (const auto& f : sc.faults) at_s = std::min(at_s, f.at_s);
    fault_frame = static_cast<std::int64_t>(std::ceil(at_s / kPwmPeriod_s - 1e-9));
  } else if (overspeed_rpm > 0.0 && !realtime) {
    // An overspeed is not injected: its onset is the period in which the true rotor
    // speed (the plant's, in process) passes the trip (the sample at its end is the
    // first beyond it); the detection time then includes the speed estimate's lag
    // (the observer's estimate is a prediction: it may see the crossing that period).
    in_process = run_in_process(sc, bit, core_arith, overspeed_rpm);
    if (in_process->speed_over < 0) {
      std::printf("FAIL: the rotor never passed the %.1f rpm trip in process\n", overspeed_rpm);
      return 1;
    }
    fault_frame = in_process->speed_over;
  } else {
    std::fprintf(stderr, "hil_fault_check: %s has no [[faults]] (and no --overspeed-rpm in lockstep)\n",
                 scenario_file.c_str());
    return 2;
  }

  OnBus b;
  std::string err;
  if (!read_bus_log(bus_log, bit, b, err)) {
    std::fprintf(stderr, "hil_fault_check: %s\n", err.c_str());
    return 2;
  }
  // A stop sends TelemetryFaults inside the step, before that step's PwmCommand;
  // the 10 ms telemetry of a step that carries on goes after its PwmCommand.
  if (b.seen) b.telemetry_at = reaction == "stop" ? b.answer_after : b.answer_before;
  int failures = 0;
  auto fail = [&](const std::string& what) {
    std::printf("FAIL: %s\n", what.c_str());
    ++failures;
  };
  if (realtime) {
    if (recovery == "self") {
      std::fprintf(stderr, "hil_fault_check: --realtime checks a latched or no recovery only\n");
      return 2;
    }
    std::int64_t on_before = 0, off_after = 0, on_after = 0;
    for (const auto& [k, on] : b.enabled) {
      const auto kk = static_cast<std::int64_t>(k);
      if (kk < fault_frame && on) ++on_before;
      if (b.telemetry_at >= 0 && kk > b.telemetry_at) (on ? on_after : off_after) += 1;
    }
    if (on_before == 0) fail("the drive never ran before the fault");
    if (b.telemetry_at < 0) {
      fail(b.seen ? "a TelemetryFaults frame carried the bit, but no PwmCommand places it" :
                    "no TelemetryFaults frame on the bus carried the bit");
    } else {
      const double detect_ms = static_cast<double>(b.telemetry_at - fault_frame) * kPwmPeriod_s * 1e3;
      std::printf("[ figure ] %s (real time): fault at SensorFrame %lld, TelemetryFaults 0x%08x at the step of SensorFrame %lld "
                  "(%.2f ms of simulated time, limit %.2f ms); after it %lld answers with PWM on, %lld off\n",
                  sc.name.c_str(), static_cast<long long>(fault_frame), b.telemetry_word,
                  static_cast<long long>(b.telemetry_at), detect_ms, max_detect_ms, static_cast<long long>(on_after),
                  static_cast<long long>(off_after));
      if (b.telemetry_at < fault_frame) fail("raised before the fault was injected");
      if (detect_ms > max_detect_ms + 1e-9) fail("raised later than the limit");
      if (reaction == "stop" && on_after != 0) fail("the PWM came on again after the stop");
      if (reaction == "stop" && off_after == 0) fail("no PWM-off answer after the stop");
      if (reaction == "carry_on" && off_after != 0) fail("the PWM went off (reaction: carry on)");
    }
    std::printf("%s (real time): %llu SensorFrames, %llu PwmCommands on the bus; %s\n", sc.name.c_str(),
                static_cast<unsigned long long>(b.sensor_frames), static_cast<unsigned long long>(b.answers),
                failures == 0 ? "raised, reacted and held as the fault table says" : "FAILED");
    return failures == 0 ? 0 : 1;
  }
  const InProcess ip = in_process ? *in_process : run_in_process(sc, bit, core_arith, overspeed_rpm);
  // every SensorFrame answered once, and as many answers as in-process periods
  if (b.repeated_answers != 0U) fail(std::to_string(b.repeated_answers) + " SensorFrames answered twice");
  if (b.enabled.size() != ip.enabled.size()) {
    fail("the bus has answers for " + std::to_string(b.enabled.size()) + " SensorFrames, the in-process run " +
         std::to_string(ip.enabled.size()) + " periods");
  }
  // reaction and recovery, period by period; a recovery by itself only up to the
  // restart (see the header: its frame is not deterministic over the bus)
  std::size_t compare_to = ip.enabled.size();
  if (recovery == "self" && ip.detected >= 0) {
    for (std::size_t k = static_cast<std::size_t>(ip.detected); k < ip.enabled.size(); ++k) {
      const auto it = b.enabled.find(static_cast<std::uint32_t>(k));
      if (ip.enabled[k] || (it != b.enabled.end() && it->second)) {
        compare_to = k;
        break;
      }
    }
    std::int64_t bus_on = -1;
    for (const auto& [k, on] : b.enabled) {
      if (on && static_cast<std::int64_t>(k) > ip.detected && bus_on < 0) bus_on = k;
    }
    if (bus_on < 0) {
      fail("over the bus the drive never restarted by itself");
    } else {
      std::printf("[ figure ] recovery over the bus: PWM on again %.2f ms after the detection (SensorFrame %lld)\n",
                  static_cast<double>(bus_on - ip.detected) * kPwmPeriod_s * 1e3, static_cast<long long>(bus_on));
    }
  }
  std::int64_t first_diff = -1, mismatches = 0;
  for (std::size_t k = 0; k < compare_to; ++k) {
    const auto it = b.enabled.find(static_cast<std::uint32_t>(k));
    if (it == b.enabled.end() || it->second != ip.enabled[k]) {
      if (first_diff < 0) first_diff = static_cast<std::int64_t>(k);
      ++mismatches;
    }
  }
  if (mismatches != 0) {
    fail("PWM enable differs from the in-process run in " + std::to_string(mismatches) + " periods, first at SensorFrame " +
         std::to_string(first_diff));
  }
  if (ip.detected < 0) {
    fail("the in-process run never raised the bit");
  } else {
    const std::size_t d = static_cast<std::size_t>(ip.detected);
    std::int64_t off_after = 0, on_again = -1;
    for (std::size_t k = d; k < ip.enabled.size(); ++k) {
      if (!ip.enabled[k]) ++off_after;
      if (!ip.enabled[k] && on_again < 0) on_again = -2;  // off seen; look for on
      if (ip.enabled[k] && on_again == -2) on_again = static_cast<std::int64_t>(k);
    }
    if (reaction == "stop" && ip.enabled[d]) fail("the detection step kept the PWM on (reaction: stop)");
    if (reaction == "carry_on" && off_after != 0) fail("the PWM went off after the detection (reaction: carry on)");
    if (recovery == "latched" && on_again >= 0) fail("the PWM came on again at " + std::to_string(on_again) + " (latched)");
    if (recovery == "self" && on_again < 0) fail("the drive never restarted by itself");
    if (recovery == "self" && on_again >= 0) {
      std::printf("[ figure ] recovery in process: PWM on again %.2f ms after the detection (SensorFrame %lld)\n",
                  static_cast<double>(on_again - ip.detected) * kPwmPeriod_s * 1e3, static_cast<long long>(on_again));
    }
  }
  if (b.telemetry_at < 0) {
    fail(b.seen ? "a TelemetryFaults frame carried the bit, but no PwmCommand places it" :
                  "no TelemetryFaults frame on the bus carried the bit");
  } else if (ip.detected >= 0) {
    const std::int64_t lag = b.telemetry_at - ip.detected;
    if (reaction == "stop" && lag != 0) {
      fail("TelemetryFaults raised at SensorFrame " + std::to_string(b.telemetry_at) + ", in process the stop was at " +
           std::to_string(ip.detected));
    }
    if (reaction == "carry_on" && (lag < 0 || lag >= static_cast<std::int64_t>(kTelemetryEveryFrames))) {
      fail("TelemetryFaults raised at SensorFrame " + std::to_string(b.telemetry_at) + ", not within 10 ms after the " +
           "in-process detection at " + std::to_string(ip.detected));
    }
    const double detect_ms = static_cast<double>(ip.detected - fault_frame) * kPwmPeriod_s * 1e3;
    std::printf("[ figure ] %s (%s): fault at SensorFrame %lld, detected at %lld (%.2f ms, table: <= %.2f ms), "
                "TelemetryFaults 0x%08x on the bus at the step of SensorFrame %lld\n",
                sc.name.c_str(), arith.c_str(), static_cast<long long>(fault_frame), static_cast<long long>(ip.detected),
                detect_ms,
                max_detect_ms, b.telemetry_word, static_cast<long long>(b.telemetry_at));
    if (ip.detected < fault_frame) fail("detected before the fault was injected");
    if (detect_ms > max_detect_ms + 1e-9) fail("detection slower than the fault table's time");
  }
  std::printf("%s: %llu SensorFrames, %llu PwmCommands on the bus; %s\n", sc.name.c_str(),
              static_cast<unsigned long long>(b.sensor_frames), static_cast<unsigned long long>(b.answers),
              failures != 0                 ? "FAILED"
              : recovery == "self" ? "detection, reaction and telemetry as in process, the restart over the bus"
                                   : "detection, reaction, telemetry and recovery as in process");
  return failures == 0 ? 0 : 1;
}
