#include "fuelpump/rt/report.hpp"

#include <cmath>
#include <cstdio>
#include <string>

namespace fuelpump::rt {

namespace {

std::string num(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.6g", v);
  return buf;
}
// ns -> us with ns resolution
std::string us(std::int64_t ns) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.3f", static_cast<double>(ns) * 1e-3);
  return buf;
}
std::string u64(std::uint64_t v) { return std::to_string(v); }
const char* boolean(bool b) { return b ? "true" : "false"; }

void histogram_json(std::ostream& os, const char* name, const Histogram& h, bool last = false) {
  os << "  " << json_string(name) << ": {\"count\": " << h.total() << ", \"min\": " << us(h.min_ns())
     << ", \"mean\": " << num(h.mean_ns() * 1e-3) << ", \"p50\": " << us(h.percentile_ppm(500'000))
     << ", \"p99\": " << us(h.percentile_ppm(990'000)) << ", \"p999\": " << us(h.percentile_ppm(999'000))
     << ", \"max\": " << us(h.max_ns()) << ", \"underflow\": " << h.underflow() << ", \"overflow\": " << h.overflow()
     << "}" << (last ? "\n" : ",\n");
}

}  // namespace

std::string json_string(const std::string& s) {
  std::string o = "\"";
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    switch (ch) {
      case '"': o += "\\\""; break;
      case '\\': o += "\\\\"; break;
      case '\n': o += "\\n"; break;
      case '\t': o += "\\t"; break;
      case '\r': o += "\\r"; break;
      default:
        if (c < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof(buf), "\\u%04x", static_cast<unsigned>(c));
          o += buf;
        } else {
          o += ch;
        }
    }
  }
  o += "\"";
  return o;
}

void write_json_report(std::ostream& os, const ReportContext& ctx, const LoopStats& st) {
  const PeriodicConfig& p = ctx.periodic;
  const RtSetupResult& t = ctx.thread;
  const SystemInfo& s = ctx.system;
  os << "{\n";
  os << "  \"tool\": " << json_string(ctx.tool) << ",\n";
  os << "  \"privileged\": " << boolean(t.privileged) << ",\n";
  os << "  \"system\": {\"kernel\": " << json_string(s.kernel_release)
     << ", \"kernel_version\": " << json_string(s.kernel_version) << ", \"machine\": " << json_string(s.machine)
     << ", \"cpu_model\": " << json_string(s.cpu_model) << ", \"online_cpus\": " << s.online_cpus
     << ", \"clocksource\": " << json_string(s.clocksource) << ", \"preempt_rt\": " << boolean(s.preempt_rt)
     << ", \"sched_rt_runtime_us\": " << s.rt_runtime_us << ", \"sched_rt_period_us\": " << s.rt_period_us << "},\n";
  os << "  \"thread\": {\"cpu\": " << t.cpu << ", \"pinned\": " << boolean(t.pinned)
     << ", \"policy\": " << json_string(t.policy()) << ", \"priority\": " << t.priority
     << ", \"mlockall\": " << boolean(t.memory_locked) << ", \"stack_prefault_bytes\": " << t.prefaulted_stack_bytes
     << ", \"cpu_dma_latency_zero\": " << boolean(t.dma_latency_zero) << ", \"timer_slack_ns\": " << t.timer_slack_ns
     << ", \"forced_unprivileged\": " << boolean(t.forced_unprivileged) << ", \"notes\": " << json_string(t.notes)
     << "},\n";
  os << "  \"loop\": {\"rate_hz\": " << num(1e9 / static_cast<double>(p.period_ns)) << ", \"period_us\": "
     << us(p.period_ns) << ", \"duration_s\": " << num(static_cast<double>(p.periods) * static_cast<double>(p.period_ns) * 1e-9)
     << ", \"mode\": " << json_string(p.hybrid() ? "hybrid" : "plain") << ", \"hybrid_spin_us\": "
     << us(p.spin_margin_ns) << ", \"deadline_threshold_us\": " << us(p.threshold_ns())
     << ", \"slow_budget_us\": " << us(p.slow_budget())
     << ", \"overrun_policy\": \"skip missed grid points, count them; absolute grid, no drift\"},\n";
  os << "  \"counts\": {\"periods\": " << u64(st.periods) << ", \"cycles\": " << u64(st.cycles)
     << ", \"skipped_periods\": " << u64(st.skipped_periods) << ", \"deadline_misses\": " << u64(st.deadline_misses)
     << ", \"late_starts\": " << u64(st.late_starts) << ", \"late_ends\": " << u64(st.late_ends)
     << ", \"misses_per_million\": " << num(st.misses_per_million()) << ", \"slow_cycles\": " << u64(st.slow_cycles)
     << ", \"slow_overruns\": " << u64(st.slow_overruns) << ", \"slow_over_budget\": " << u64(st.slow_over_budget)
     << ", \"slow_delayed_fast\": " << u64(st.slow_delayed_fast) << ", \"hybrid_spin_missed\": "
     << u64(st.spin_missed) << ", \"hybrid_spin_total_ms\": " << num(static_cast<double>(st.spin_total_ns) * 1e-6)
     << ", \"events_dropped\": " << u64(ctx.events_dropped) << ", \"max_latency_cycle\": "
     << u64(st.max_latency_cycle) << ", \"max_exec_cycle\": " << u64(st.max_exec_cycle) << "},\n";
  os << "  \"histogram\": {\"min_us\": " << us(Histogram::kMinNs) << ", \"max_us\": " << us(Histogram::kMaxNs)
     << ", \"bins_per_decade\": " << Histogram::kBinsPerDecade
     << ", \"percentile_resolution_pct\": " << num((Histogram::kBinRatio - 1.0) * 100.0)
     << ", \"percentile_rule\": \"nearest rank; upper edge of its bin, capped at the exact max\"},\n";
  os << "  \"units\": \"us\",\n";
  histogram_json(os, "latency_us", st.latency);
  histogram_json(os, "exec_us", st.exec);
  histogram_json(os, "exec_fast_us", st.exec_fast);
  histogram_json(os, "exec_slow_cycle_us", st.exec_slow);
  histogram_json(os, "period_us", st.period);
  const std::int64_t slow_p50 = st.exec_slow.percentile_ppm(500'000) - st.exec_fast.percentile_ppm(500'000);
  os << "  \"slow_step_p50_us_by_difference\": " << (st.exec_slow.total() > 0 && st.exec_fast.total() > 0 ? us(slow_p50) : "null")
     << ",\n";
  os << "  \"app\": {";
  for (std::size_t i = 0; i < ctx.app.size(); ++i) {
    os << (i == 0 ? "" : ", ") << json_string(ctx.app[i].first) << ": " << ctx.app[i].second;
  }
  os << "}\n}\n";
}

void write_histogram_csv(std::ostream& os, const LoopStats& st) {
  os << "histogram,lower_us,upper_us,count\n";
  const std::pair<const char*, const Histogram*> all[] = {{"latency", &st.latency},
                                                          {"exec", &st.exec},
                                                          {"exec_fast", &st.exec_fast},
                                                          {"exec_slow_cycle", &st.exec_slow},
                                                          {"period", &st.period}};
  for (const auto& [name, h] : all) {
    for (std::size_t b = 0; b < Histogram::kBins; ++b) {
      os << name << ',' << us(Histogram::lower_edge_ns(b)) << ','
         << (b + 1U == Histogram::kBins ? std::string("inf") : us(Histogram::upper_edge_ns(b))) << ',' << h->count(b)
         << '\n';
    }
  }
}

}  // namespace fuelpump::rt
