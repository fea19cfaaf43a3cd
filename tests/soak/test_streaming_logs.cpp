// The rig's streamed logs (issue 12, soak): fuelpump-fw's bus log (RecordingBus)
// and step log (StepLogWriter), fuelpump-plant's plant.csv (PlantLogWriter).
// Each writes the same bytes as writing the whole run at the end did, goes to
// its file while the run goes (not only at exit), and holds a bounded buffer.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "firmware_step_log.hpp"
#include "fuelpump/hal/bus.hpp"
#include "fuelpump/hal/bus_options.hpp"
#include "fuelpump/hal/candump_log.hpp"
#include "fuelpump/rig/plant_record.hpp"
#include "recording_bus.hpp"

namespace fh = fuelpump::hal;
namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// -1 when equal, else the first byte where they differ (gtest's diff of two
// megabyte strings would take minutes).
long first_difference(const std::string& a, const std::string& b) {
  const std::size_t n = std::min(a.size(), b.size());
  for (std::size_t i = 0; i < n; ++i) {
    if (a[i] != b[i]) return static_cast<long>(i);
  }
  return a.size() == b.size() ? -1 : static_cast<long>(n);
}

fs::path temp_path(const std::string& name) {
  return fs::temp_directory_path() / ("fuelpump_soak_" + std::to_string(::getpid()) + "_" + name);
}

// A bus whose receive() hands out queued frames with the given stamps, at most
// `per_call` a call; sends go nowhere.
class ScriptBus final : public fh::Bus {
 public:
  struct Item {
    fh::CanFrame f;
    std::int64_t stamp;
  };
  std::vector<Item> queue;
  std::size_t next = 0;
  int per_call = 1000;
  using Bus::receive;
  bool send(const fh::CanFrame&) override { return true; }
  int receive(fh::CanFrame* out, int max, int, std::int64_t* stamps) override {
    int n = 0;
    while (n < max && n < per_call && next < queue.size()) {
      out[n] = queue[next].f;
      stamps[n] = queue[next].stamp;
      ++n;
      ++next;
    }
    return n;
  }
  const char* name() const override { return "script"; }
  const char* last_error() const override { return ""; }
  fh::BusStats stats() const override { return {}; }
};

fh::CanFrame frame(std::uint32_t id, std::uint32_t k) {
  fh::CanFrame f{};
  f.id = id;
  f.len = 8;
  for (int i = 0; i < 4; ++i) f.data[i] = static_cast<std::uint8_t>(k >> (8 * i));
  return f;
}

// The test's wall clock (ns): RecordingBus stamps sends and settles the order with it.
std::int64_t g_now = 1'700'000'000'000'000'000LL;
std::int64_t fake_now() { return g_now; }

struct Logged {
  fh::CanFrame f;
  std::int64_t stamp;
};

// What the firmware did before streaming: every record in memory, a stable sort
// by stamp at exit, then every line written.
void write_reference(const fs::path& p, std::vector<Logged> rec) {
  std::string err;
  auto w = fh::CandumpWriter::open(p.string(), "udp0", &err);
  ASSERT_TRUE(w) << err;
  std::stable_sort(rec.begin(), rec.end(), [](const Logged& a, const Logged& b) { return a.stamp < b.stamp; });
  for (const Logged& r : rec) ASSERT_TRUE(w->write(r.f, r.stamp));
  ASSERT_TRUE(w->flush());
}

struct BusRun {
  std::uint64_t logged_mid_run = 0;
  std::size_t most_buffered = 0;
  std::uint64_t forced = 0, out_of_order = 0, logged = 0;
  std::string streamed, reference;
};

// The firmware's pattern, 20000 steps: a receive hands out the frames that
// arrived 0-3 ms ago (kernel stamps, some equal), then the answer is sent
// (stamped now: ahead of frames still queued). per_call < 32: a receive never
// drains the queue (the order never settles: forced writes). late_frame: one
// frame stamped 10 s back arrives after later ones were written.
BusRun run_bus(std::size_t capacity, int per_call, bool late_frame) {
  BusRun r;
  const fs::path streamed = temp_path("bus_streamed.log"), ref = temp_path("bus_reference.log");
  ScriptBus inner;
  inner.per_call = per_call;
  std::string err;
  {
    auto log = fh::CandumpWriter::open(streamed.string(), "udp0", &err);
    EXPECT_TRUE(log) << err;
    fuelpump::fw::RecordingBus bus(inner, *log, capacity, &fake_now);
    std::vector<Logged> all;
    std::mt19937 rng(12);
    fh::CanFrame buf[32];
    std::int64_t stamps[32];
    for (std::uint32_t k = 0; k < 20000; ++k) {
      g_now += 50'000 + static_cast<std::int64_t>(rng() % 2'000'000);  // 50 us to 2 ms a step
      const int m = 1 + static_cast<int>(rng() % 3);
      for (int i = 0; i < m; ++i) {
        const bool same = i > 0 && rng() % 4 == 0;
        const std::int64_t st = same ? inner.queue.back().stamp : g_now - static_cast<std::int64_t>(rng() % 3'000'000);
        inner.queue.push_back({frame(0x101 + static_cast<std::uint32_t>(i), k), st});
      }
      if (late_frame && k == 15000) inner.queue.push_back({frame(0x7FF, k), g_now - 10'000'000'000LL});
      const int n = bus.receive(buf, 32, 0, stamps);
      for (int i = 0; i < n; ++i) all.push_back({buf[i], stamps[i]});
      g_now += 10'000;
      const fh::CanFrame ans = frame(0x100, k);
      EXPECT_TRUE(bus.send(ans));
      all.push_back({ans, g_now});
      r.most_buffered = std::max(r.most_buffered, bus.buffered());
      if (k == 10000) r.logged_mid_run = bus.logged();
    }
    int n = 0;  // what is still queued
    while ((n = bus.receive(buf, 32, 0, stamps)) > 0) {
      for (int i = 0; i < n; ++i) all.push_back({buf[i], stamps[i]});
    }
    EXPECT_TRUE(bus.finish());
    r.forced = bus.forced_writes();
    r.out_of_order = bus.out_of_order();
    r.logged = bus.logged();
    EXPECT_EQ(r.logged, all.size());
    write_reference(ref, all);
  }
  r.streamed = slurp(streamed);
  r.reference = slurp(ref);
  fs::remove(streamed);
  fs::remove(ref);
  return r;
}

}  // namespace

TEST(StreamedBusLog, SameBytesAsTheWholeRunSortedAtExitAndWrittenAsItGoes) {
  const BusRun r = run_bus(1024, 32, false);
  EXPECT_GT(r.logged, 40000U);
  EXPECT_EQ(first_difference(r.streamed, r.reference), -1);  // byte for byte
  EXPECT_EQ(r.forced, 0U);
  EXPECT_EQ(r.out_of_order, 0U);
  EXPECT_GT(r.logged_mid_run, 20000U);  // half way, most frames were already in the log
  EXPECT_LE(r.most_buffered, 1024U);    // and the buffer stayed within its capacity
}

TEST(StreamedBusLog, ABufferThatFillsBeforeTheOrderSettlesIsWrittenAndCounted) {
  // Never a drained queue (one frame a call): nothing settles; the buffer is written when full.
  const BusRun r = run_bus(64, 1, false);
  EXPECT_GT(r.forced, 0U);
  EXPECT_LE(r.most_buffered, 64U);
  EXPECT_GT(r.logged_mid_run, 0U);
}

TEST(StreamedBusLog, AFrameStampedBeforeOneAlreadyWrittenIsCounted) {
  const BusRun r = run_bus(1024, 32, true);
  EXPECT_EQ(r.out_of_order, 1U);
  EXPECT_NE(first_difference(r.streamed, r.reference), -1);  // the one case the stream cannot sort: said, never hidden
}

namespace {

std::vector<fuelpump::fw::StepRecord> step_rows(std::size_t n) {
  std::vector<fuelpump::fw::StepRecord> rows(n);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-400.0F, 400.0F);
  for (std::size_t k = 0; k < n; ++k) {
    fuelpump::fw::StepRecord& r = rows[k];
    r.sensor_counter = static_cast<std::uint32_t>(k);
    r.omega_est_rad_s = u(rng);
    r.omega_ref_rad_s = u(rng);
    r.id_ref_A = u(rng);
    r.ud_V = u(rng);
    r.uq_V = u(rng);
    r.u_demand_V = u(rng);
    r.u_limit_V = u(rng);
    r.voltage_limited = static_cast<std::uint32_t>(rng() % 2);
    r.ym_omega_rad_s = u(rng);
    r.s2 = u(rng);
    r.eps2 = u(rng) * 1e-6F;
    r.gam2 = u(rng) * 1e6F;
    for (float& d : r.duty) d = u(rng) / 800.0F + 0.5F;
  }
  return rows;
}

}  // namespace

TEST(StreamedStepLog, SameBytesAsWriteStepLogAndOnDiskBeforeTheEnd) {
  const auto rows = step_rows(30000);
  const fs::path a = temp_path("steps_streamed.csv"), b = temp_path("steps_whole.csv");
  std::string err;
  auto w = fuelpump::fw::open_step_log(a.string(), &err);
  ASSERT_TRUE(w) << err;
  for (const auto& r : rows) w->write(r);
  EXPECT_GT(fs::file_size(a), 2 * fuelpump::fw::StepLogWriter::kBuffer);  // streamed: most of it written already
  EXPECT_TRUE(w->close());
  EXPECT_EQ(w->rows(), rows.size());
  ASSERT_TRUE(fuelpump::fw::write_step_log(b.string(), rows));
  EXPECT_EQ(first_difference(slurp(a), slurp(b)), -1);
  fs::remove(a);
  fs::remove(b);
}

TEST(StreamedStepLog, AnUnwritablePathIsAClearError) {
  std::string err;
  EXPECT_FALSE(fuelpump::fw::open_step_log("/nonexistent-dir/steps.csv", &err));
  EXPECT_NE(err.find("cannot write /nonexistent-dir/steps.csv"), std::string::npos) << err;
}

TEST(StreamedPlantLog, SameBytesAsWritePlantLogAndOnDiskBeforeTheEnd) {
  std::vector<fuelpump::rig::PlantRecord> rows(30000);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1e3, 1e3);
  for (auto& r : rows) r = {u(rng), u(rng) * 1e-6, u(rng) * 1e-6, u(rng), u(rng), u(rng), u(rng), u(rng), u(rng) * 1e4, u(rng), u(rng)};
  const fs::path a = temp_path("plant_streamed.csv"), b = temp_path("plant_whole.csv");
  auto w = fuelpump::rig::open_plant_log(a.string());
  ASSERT_TRUE(w);
  for (const auto& r : rows) w->write(r);
  EXPECT_GT(fs::file_size(a), 2 * fuelpump::rig::PlantLogWriter::kBuffer);
  EXPECT_TRUE(w->close());
  EXPECT_EQ(w->rows(), rows.size());
  ASSERT_TRUE(fuelpump::rig::write_plant_log(b.string(), rows));
  EXPECT_EQ(first_difference(slurp(a), slurp(b)), -1);
  fs::remove(a);
  fs::remove(b);
}

// The rows are formatted with std::to_chars (printf is the cost of a lockstep period):
// byte for byte what the printf formats of the log's definition write (%.17g per double
// in plant.csv, %u and %.9g per float in the step log), on random values, the extremes
// and the non-finite ones.
namespace {

std::string row_of(const std::function<bool(std::FILE*)>& write) {
  char* buf = nullptr;
  std::size_t len = 0;
  std::FILE* f = open_memstream(&buf, &len);
  EXPECT_NE(f, nullptr);
  EXPECT_TRUE(write(f));
  std::fclose(f);
  std::string s(buf, len);
  std::free(buf);
  return s;
}

std::vector<double> awkward_doubles() {
  std::vector<double> v = {0.0, -0.0, 1.0, 0.1, 1e-300, 5e-324, 1.7976931348623157e308, 123456789012345678.0,
                           std::numeric_limits<double>::quiet_NaN(), -std::numeric_limits<double>::infinity(),
                           std::numeric_limits<double>::infinity(), 2.5e-5, 1.0 / 3.0};
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> m(-1.0, 1.0);
  std::uniform_int_distribution<int> e(-40, 40);
  for (int i = 0; i < 20000; ++i) v.push_back(m(rng) * std::pow(10.0, e(rng)));
  return v;
}

}  // namespace

TEST(PlantLogRow, TheBytesOfPrintfPercent17g) {
  const std::vector<double> v = awkward_doubles();
  for (std::size_t i = 0; i + 11 <= v.size(); i += 7) {
    const fuelpump::rig::PlantRecord r{v[i],     v[i + 1], v[i + 2], v[i + 3], v[i + 4], v[i + 5],
                                       v[i + 6], v[i + 7], v[i + 8], v[i + 9], v[i + 10]};
    const std::uint64_t k = i * 0x9E3779B97F4A7C15ULL;
    const std::string got = row_of([&](std::FILE* f) { return fuelpump::rig::write_plant_row(f, k, r); });
    char want[1024];
    std::snprintf(want, sizeof want, "%llu,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n",
                  static_cast<unsigned long long>(k), r.t_s, r.flowmeter_m3_s, r.flow_m3_s, r.omega_rad_s, r.id_A,
                  r.iq_A, r.ix_A, r.iy_A, r.Po_Pa, r.TL_Nm, r.Te_Nm);
    ASSERT_EQ(got, want) << i;
  }
}

TEST(StepLogRow, TheBytesOfPrintfPercent9g) {
  const std::vector<double> v = awkward_doubles();
  for (std::size_t i = 0; i + 17 <= v.size(); i += 5) {
    fuelpump::fw::StepRecord r{};
    const auto f32 = [&](std::size_t j) { return static_cast<float>(v[i + j]); };  // beyond float's range: inf
    r.sensor_counter = static_cast<std::uint32_t>(i * 2654435761U);
    r.omega_est_rad_s = f32(0);
    r.omega_ref_rad_s = f32(1);
    r.id_ref_A = f32(2);
    r.ud_V = f32(3);
    r.uq_V = f32(4);
    r.u_demand_V = f32(5);
    r.u_limit_V = f32(6);
    r.voltage_limited = static_cast<std::uint32_t>(i % 3);
    r.ym_omega_rad_s = f32(7);
    r.s2 = f32(8);
    r.eps2 = f32(9);
    r.gam2 = f32(10);
    for (int d = 0; d < 6; ++d) r.duty[d] = f32(11 + static_cast<std::size_t>(d));
    const std::string got = row_of([&](std::FILE* f) { return fuelpump::fw::write_step_row(f, r); });
    char want[1024];
    int n = std::snprintf(want, sizeof want, "%u,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%u,%.9g,%.9g,%.9g,%.9g",
                          r.sensor_counter, static_cast<double>(r.omega_est_rad_s), static_cast<double>(r.omega_ref_rad_s),
                          static_cast<double>(r.id_ref_A), static_cast<double>(r.ud_V), static_cast<double>(r.uq_V),
                          static_cast<double>(r.u_demand_V), static_cast<double>(r.u_limit_V), r.voltage_limited,
                          static_cast<double>(r.ym_omega_rad_s), static_cast<double>(r.s2),
                          static_cast<double>(r.eps2), static_cast<double>(r.gam2));
    for (float d : r.duty) n += std::snprintf(want + n, sizeof want - static_cast<std::size_t>(n), ",%.9g", static_cast<double>(d));
    std::snprintf(want + n, sizeof want - static_cast<std::size_t>(n), "\n");
    ASSERT_EQ(got, want) << i;
  }
}
