// SocketCAN self-test of the HAL: every protocol message through SocketCanBus on a
// real (virtual) CAN interface. Linked -static; runs inside tools/vcan-vm
// (tests/hal/hal_vcan_selftest.sh), or on any host with vcan0.
//
//   hal_socketcan_selftest [--iface IF] [--log PATH] [--classic-iface IF2] [--periods N]
//
//   1. Four buses via make_bus("socketcan:IF"): firmware (filter 0x101 0x200 0x201),
//      plant (filter 0x100 0x300 0x301 0x302), a monitor without filter whose
//      LoggingBus writes candump -L lines to PATH, and a bus with receive_own.
//   2. The plant side sends SensorFrame, FuelCommand, DriveControl; the firmware side
//      PwmCommand and the three telemetry frames. Each arrives once, in order, byte
//      for byte, decodes (commands through CommandReceiver), with a kernel time stamp.
//   3. Filters: nothing else reaches the firmware or the plant; recv-own off: a bus
//      never gets its own frame; recv-own on: it does.
//   4. N lockstep periods (default 2000) SensorFrame -> PwmCommand: no frame lost.
//   5. Errors: a missing interface, a non-CAN interface, CAN FD on a classic-only one.
// Exit status 0 when every check passed, 1 otherwise, 2 on bad usage.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "fuelpump/hal/bus_factory.hpp"
#include "fuelpump/hal/candump_log.hpp"
#include "fuelpump/hal/socketcan_bus.hpp"
#include "fuelpump/protocol/protocol.hpp"

namespace fh = fuelpump::hal;
namespace fp = fuelpump::protocol;
using fh::CanFrame;

namespace {

int g_fail = 0;
int g_pass = 0;

void check(bool ok, const std::string& what) {
  if (ok) {
    ++g_pass;
    std::printf("ok   %s\n", what.c_str());
  } else {
    ++g_fail;
    std::printf("FAIL %s\n", what.c_str());
  }
  std::fflush(stdout);
}

constexpr int kFrameTimeoutUs = 3000000;  // generous: TCG has multi-millisecond spikes
constexpr int kQuietUs = 300000;

std::unique_ptr<fh::Bus> open_bus(const std::string& spec, const fh::BusOptions& opt, const std::string& role) {
  fh::BusOpenResult r = fh::make_bus(spec, opt);
  check(static_cast<bool>(r), "open " + role + " bus " + spec + (r ? "" : ": " + r.error));
  return std::move(r.bus);
}

std::vector<std::uint32_t> ids(const std::uint32_t* b, std::size_t n) { return std::vector<std::uint32_t>(b, b + n); }

// Receives exactly want.size() frames and compares them.
void expect_frames(fh::Bus& bus, const std::vector<CanFrame>& want, const std::string& who) {
  std::vector<CanFrame> got(want.size());
  std::vector<std::int64_t> stamps(want.size());
  std::size_t n = 0;
  while (n < want.size()) {
    const int k = bus.receive(got.data() + n, static_cast<int>(want.size() - n), kFrameTimeoutUs, stamps.data() + n);
    if (k <= 0) break;
    n += static_cast<std::size_t>(k);
  }
  check(n == want.size(), who + " received " + std::to_string(n) + " of " + std::to_string(want.size()) + " frames");
  const std::int64_t now = fh::realtime_ns();
  for (std::size_t i = 0; i < n; ++i) {
    char tag[64];
    std::snprintf(tag, sizeof tag, "%s frame %zu (id %03X)", who.c_str(), i, static_cast<unsigned>(want[i].id));
    check(fh::same_frame(got[i], want[i]), std::string(tag) + ": id, kind, length, bytes");
    check(stamps[i] > now - 5000000000LL && stamps[i] <= now + 1000000LL,
          std::string(tag) + ": SO_TIMESTAMP within 5 s of now");
  }
}

void expect_quiet(fh::Bus& bus, const std::string& who) {
  CanFrame f;
  const int k = bus.receive(&f, 1, kQuietUs);
  char what[96];
  std::snprintf(what, sizeof what, "%s: nothing else arrives (got %d, id %03X)", who.c_str(), k,
                k > 0 ? static_cast<unsigned>(f.id) : 0U);
  check(k == 0, what);
}

}  // namespace

int main(int argc, char** argv) {
  std::string iface = "vcan0";
  std::string log_path;
  std::string classic_iface;
  long periods = 2000;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--iface" && i + 1 < argc) {
      iface = argv[++i];
    } else if (a == "--log" && i + 1 < argc) {
      log_path = argv[++i];
    } else if (a == "--classic-iface" && i + 1 < argc) {
      classic_iface = argv[++i];
    } else if (a == "--periods" && i + 1 < argc) {
      periods = std::strtol(argv[++i], nullptr, 10);
    } else {
      std::fprintf(stderr, "usage: hal_socketcan_selftest [--iface IF] [--log PATH] [--classic-iface IF] [--periods N]\n");
      return 2;
    }
  }
  std::string why;
  if (!fh::socketcan_available(&why)) {
    const fh::BusOpenResult r = fh::make_bus("socketcan:" + iface);
    std::fprintf(stderr, "hal_socketcan_selftest: %s\n", r.error.c_str());
    return 1;
  }
  const std::string spec = "socketcan:" + iface;

  // ---- 1. buses -------------------------------------------------------------------
  fh::BusOptions fw_opt;
  fw_opt.rx_ids = ids(fp::kFirmwareRxIds, sizeof fp::kFirmwareRxIds / sizeof fp::kFirmwareRxIds[0]);
  fh::BusOptions plant_opt;
  plant_opt.rx_ids = ids(fp::kPlantRxIds, sizeof fp::kPlantRxIds / sizeof fp::kPlantRxIds[0]);
  for (std::uint32_t id : fp::kEngineRxIds) plant_opt.rx_ids.push_back(id);  // this process also plays the engine controller
  fh::BusOptions own_opt;
  own_opt.receive_own = true;
  own_opt.rx_ids = {0x7F0};
  auto fw = open_bus(spec, fw_opt, "firmware");
  auto pl = open_bus(spec, plant_opt, "plant");
  auto mon_raw = open_bus(spec, {}, "monitor");
  auto own = open_bus(spec, own_opt, "receive-own");
  if (!fw || !pl || !mon_raw || !own) return 1;
  if (auto* s = dynamic_cast<fh::SocketCanBus*>(fw.get())) {
    check(s->fd_capable(), iface + " MTU " + std::to_string(s->mtu()) + " (CAN FD capable)");
  }
  check(std::string(fw->name()) == iface, std::string("bus name is the interface: ") + fw->name());

  std::unique_ptr<fh::CandumpWriter> log;
  if (!log_path.empty()) {
    std::string err;
    log = fh::CandumpWriter::open(log_path, iface, &err);
    check(log != nullptr, "open candump log " + log_path + (log ? "" : ": " + err));
    if (!log) return 1;
  }
  std::FILE* null_sink = std::fopen("/dev/null", "w");
  fh::CandumpWriter null_log(null_sink, iface);
  auto mon = std::make_unique<fh::LoggingBus>(*mon_raw, log ? *log : null_log, false, true);

  // ---- 2. every message ----------------------------------------------------------
  std::vector<CanFrame> to_fw, to_plant;
  CanFrame f;
  fp::SensorFrame sf{};
  sf.frame_counter = 1;
  sf.time_ns = 50000;
  sf.i_phase_A[0] = 12.5F;
  sf.theta_m_rad = 1.0F;
  sf.vdc_V = 270.0F;
  sf.flowmeter_m3_s = 9.3e-4F;
  fp::encode(sf, f);
  to_fw.push_back(f);
  fp::encode(fp::FuelCommand{56.0F, 10.0F}, 3, f);
  to_fw.push_back(f);
  fp::DriveControl dc{};
  dc.enable = true;
  dc.controller = fp::Controller::kPasmc;
  dc.lockstep = true;
  fp::encode(dc, 7, f);
  to_fw.push_back(f);

  fp::PwmCommand pc{};
  pc.frame_counter = 1;
  pc.sensor_counter = 1;
  for (int i = 0; i < 6; ++i) pc.duty[i] = 0.5F + 0.01F * static_cast<float>(i);
  pc.enable = true;
  fp::encode(pc, f);
  to_plant.push_back(f);
  fp::encode(fp::TelemetryFlow{55.5F, 5990.0F, 56.0F}, f);
  to_plant.push_back(f);
  fp::encode(fp::TelemetryCurrents{-0.5F, 23.0F, 0.05F, -0.04F}, f);
  to_plant.push_back(f);
  fp::TelemetryStatus ts{};
  ts.state = fp::DriveState::kRunning;
  ts.last_counter = 3;
  fp::encode(ts, f);
  to_plant.push_back(f);

  auto send_checked = [](fh::Bus& bus, const CanFrame& x, const char* who) {
    const bool ok = bus.send(x);
    char what[160];
    std::snprintf(what, sizeof what, "%s sends %03X%s%s", who, static_cast<unsigned>(x.id), ok ? "" : ": ",
                  ok ? "" : bus.last_error());
    check(ok, what);
  };
  for (const CanFrame& x : to_fw) send_checked(*pl, x, "plant");
  for (const CanFrame& x : to_plant) send_checked(*fw, x, "firmware");
  expect_frames(*fw, to_fw, "firmware");
  expect_frames(*pl, to_plant, "plant");
  std::vector<CanFrame> all = to_fw;
  all.insert(all.end(), to_plant.begin(), to_plant.end());
  expect_frames(*mon, all, "monitor");

  // decode on the receiving side
  {
    fp::SensorFrame d{};
    check(fp::decode(to_fw[0], d) == fp::RxStatus::kOk && d.vdc_V == 270.0F, "SensorFrame decodes");
    fp::CommandReceiver rx;
    const fp::CommandRx a = rx.process(to_fw[1], 1000);
    check(a.ok() && a.kind == fp::CommandKind::kFuel && a.fuel.flow_lpm == 56.0F, "FuelCommand accepted (E2E)");
    const fp::CommandRx b = rx.process(to_fw[2], 1000);
    check(b.ok() && b.control.controller == fp::Controller::kPasmc && b.control.lockstep, "DriveControl accepted (E2E)");
    fp::PwmCommand p{};
    check(fp::decode(to_plant[0], p) == fp::RxStatus::kOk && p.duty[5] == pc.duty[5], "PwmCommand decodes");
    fp::TelemetryStatus s{};
    check(fp::decode(to_plant[3], s) == fp::RxStatus::kOk && s.state == fp::DriveState::kRunning,
          "TelemetryStatus decodes");
  }
  if (log) check(log->flush() && log->lines() == all.size(), "monitor logged " + std::to_string(all.size()) + " lines");

  // ---- 3. filters and own messages -----------------------------------------------
  CanFrame probe{};
  probe.id = 0x7F0;
  probe.len = 2;
  probe.data[0] = 0xCA;
  probe.data[1] = 0xFE;
  check(own->send(probe), "receive-own bus sends 7F0");
  {
    CanFrame g;
    const int k = own->receive(&g, 1, kFrameTimeoutUs);
    check(k == 1 && fh::same_frame(g, probe), "CAN_RAW_RECV_OWN_MSGS on: own frame comes back");
  }
  CanFrame g;
  check(mon_raw->receive(&g, 1, kFrameTimeoutUs) == 1 && fh::same_frame(g, probe), "monitor sees 7F0");
  check(mon_raw->send(probe), "monitor sends 7F0");
  check(own->receive(&g, 1, kFrameTimeoutUs) == 1 && fh::same_frame(g, probe), "receive-own bus sees the monitor's 7F0");
  expect_quiet(*mon_raw, "monitor (CAN_RAW_RECV_OWN_MSGS off: not its own 7F0)");
  expect_quiet(*fw, "firmware (kernel filter)");
  expect_quiet(*pl, "plant (kernel filter)");
  mon.reset();
  mon_raw.reset();  // not drained during the lockstep run
  own.reset();

  // ---- 4. lockstep -----------------------------------------------------------------
  {
    fp::SequenceTracker at_fw, at_plant;
    long n = 0;
    bool ok = true;
    for (; n < periods && ok; ++n) {
      fp::SensorFrame s{};
      s.frame_counter = static_cast<std::uint32_t>(n);
      s.time_ns = static_cast<std::uint64_t>(n) * 50000U;
      s.theta_m_rad = static_cast<float>(n % 600) * 0.01F;
      fp::encode(s, f);
      ok = pl->send(f);
      CanFrame in;
      ok = ok && fw->receive(&in, 1, kFrameTimeoutUs) == 1;
      fp::SensorFrame rs{};
      ok = ok && fp::decode(in, rs) == fp::RxStatus::kOk;
      ok = ok && at_fw.observe(rs.frame_counter) == (n == 0 ? fp::SeqEvent::kFirst : fp::SeqEvent::kNext);
      fp::PwmCommand c{};
      c.frame_counter = static_cast<std::uint32_t>(n + 100);
      c.sensor_counter = rs.frame_counter;
      c.duty[0] = rs.theta_m_rad;
      fp::encode(c, f);
      ok = ok && fw->send(f);
      ok = ok && pl->receive(&in, 1, kFrameTimeoutUs) == 1;
      fp::PwmCommand rc{};
      ok = ok && fp::decode(in, rc) == fp::RxStatus::kOk && rc.sensor_counter == s.frame_counter &&
           rc.duty[0] == s.theta_m_rad;
      ok = ok && at_plant.observe(rc.frame_counter) == (n == 0 ? fp::SeqEvent::kFirst : fp::SeqEvent::kNext);
    }
    check(ok && n == periods, std::to_string(n) + " of " + std::to_string(periods) +
                                  " lockstep periods SensorFrame -> PwmCommand, none lost or reordered");
  }

  // ---- 5. errors -----------------------------------------------------------------------
  {
    const fh::BusOpenResult r = fh::make_bus("socketcan:fpnosuch0");
    check(!r && r.error.find("no such network interface") != std::string::npos, "missing interface: " + r.error);
    const fh::BusOpenResult lo = fh::make_bus("socketcan:lo");
    check(!lo && lo.error.find("socketcan:lo") != std::string::npos, "non-CAN interface: " + lo.error);
    if (!classic_iface.empty()) {
      auto c = open_bus("socketcan:" + classic_iface, {}, "classic-only");
      if (c) {
        auto* s = dynamic_cast<fh::SocketCanBus*>(c.get());
        check(s != nullptr && !s->fd_capable(), classic_iface + " is classic only (MTU 16)");
        CanFrame fdf;
        fp::encode(sf, fdf);
        const bool refused = !c->send(fdf);
        const std::string reason = c->last_error();
        check(refused && reason.find("MTU") != std::string::npos, "CAN FD frame refused on a classic interface: " + reason);
        CanFrame cl;
        fp::encode(fp::FuelCommand{1.0F, 1.0F}, 0, cl);
        check(c->send(cl), "classic frame sent on the classic interface");
      }
    }
  }
  std::fclose(null_sink);
  std::printf("hal_socketcan_selftest: %d passed, %d failed\n", g_pass, g_fail);
  return g_fail == 0 ? 0 : 1;
}
