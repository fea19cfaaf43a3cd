#include "closed_loop.hpp"

#include "engine_link.hpp"
#include "fuelpump/app/firmware_app.hpp"
#include "fuelpump/rig/plant_errors.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <ostream>
#include <stdexcept>
#include <string>

namespace fuelpump::sim {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kRadSToRpm = 60.0 / (2.0 * kPi);

// The PWM rate in whole hertz: the firmware's float period (4.99999987e-05 s) is
// neither the plant's period nor the one the checked-in design used.
double pwm_frequency_hz(const core::DriveConfig<Scalar>& cfg) {
  return std::round(1.0 / static_cast<double>(cfg.pwm_period_s));
}
}  // namespace

core::SensorInputs<Scalar> to_firmware(const plant::SensorSample& s) {
  core::SensorInputs<Scalar> in{};
  for (std::size_t i = 0; i < 6; ++i) in.i_phase_A[i] = static_cast<Scalar>(s.i_phase_A[i]);
  in.theta_m_rad = static_cast<Scalar>(s.theta_m_rad);
  in.vdc_V = static_cast<Scalar>(s.vdc_V);
  in.flowmeter_m3_s = static_cast<Scalar>(s.flowmeter_m3_s);
  return in;
}

MovingAverageOvershoot::MovingAverageOvershoot(const StepSpec& st, double window_s, double period_s)
    : st_(st),
      n_(static_cast<std::size_t>(std::max(1L, std::lround(window_s / period_s)))),
      dir_(st.to_m3_s > st.from_m3_s ? 1.0 : -1.0),
      size_(std::fabs(st.to_m3_s - st.from_m3_s)) {}

void MovingAverageOvershoot::add(double t_s, double flowmeter_m3_s) {
  sum_ += flowmeter_m3_s;
  if (i_ >= n_) {  // the ring is full: the oldest sample (i - n) leaves the sum and its slot
    sum_ -= ring_[next_];
    ring_[next_] = flowmeter_m3_s;
    next_ = next_ + 1 == n_ ? 0 : next_ + 1;
  } else {
    ring_.push_back(flowmeter_m3_s);
  }
  ++i_;
  if (i_ < n_ || t_s < st_.at_s || t_s > st_.until_s) return;
  const double avg = sum_ / static_cast<double>(n_);
  worst_ = std::fmax(worst_, dir_ * (avg - st_.to_m3_s) / size_ * 100.0);
}

std::optional<double> moving_average_overshoot_pct(const std::vector<double>& t_s,
                                                   const std::vector<double>& flowmeter_m3_s, const StepSpec& st,
                                                   double window_s, double period_s) {
  if (t_s.size() != flowmeter_m3_s.size())
    throw std::invalid_argument("moving_average_overshoot_pct: " + std::to_string(flowmeter_m3_s.size()) +
                                " flowmeter samples, " + std::to_string(t_s.size()) + " times");
  MovingAverageOvershoot m(st, window_s, period_s);
  for (std::size_t i = 0; i < t_s.size(); ++i) m.add(t_s[i], flowmeter_m3_s[i]);
  return m.result();
}

std::optional<double> moving_average_overshoot_pct(const std::vector<TraceRow>& rows, const StepSpec& st,
                                                   double window_s, double period_s) {
  std::vector<double> t, y;
  t.reserve(rows.size());
  y.reserve(rows.size());
  for (const TraceRow& r : rows) {
    t.push_back(r.t_s);
    y.push_back(r.flowmeter_m3_s);
  }
  return moving_average_overshoot_pct(t, y, st, window_s, period_s);
}

const char* controller_name(core::ControllerKind k) {
  switch (k) {
    case core::ControllerKind::kPi: return "pi";
    case core::ControllerKind::kSmc: return "smc";
    case core::ControllerKind::kPasmc: return "pasmc";
  }
  return "?";
}

core::ControllerKind parse_controller(const std::string& name) {
  if (name == "pi") return core::ControllerKind::kPi;
  if (name == "smc") return core::ControllerKind::kSmc;
  if (name == "pasmc") return core::ControllerKind::kPasmc;
  throw std::invalid_argument("unknown controller '" + name + "' (expected pi, smc or pasmc)");
}

app::Arith parse_arith(const std::string& name) {
  if (name == "float") return app::Arith::kFloat;
  if (name == "fixed") return app::Arith::kFixed;
  throw std::invalid_argument("unknown arithmetic '" + name + "' (expected float or fixed)");
}

core::DriveConfig<Scalar> make_drive_config(const RunOptions& opt, design::DesignResult* design_out) {
  core::DriveConfig<Scalar> cfg = opt.drive;
  cfg.controller = opt.controller;
  design::DesignSpec spec = opt.design;
  // The slow period in double from the PWM frequency (20 kHz / 10 = 0.5 ms exactly):
  // the float period would give gains that differ in the last bits from the
  // checked-in design the target builds use.
  const double pwm_hz = pwm_frequency_hz(cfg);
  spec.slow_period_s = static_cast<double>(cfg.slow_divider) / pwm_hz;
  spec.preview_s = opt.preview_ms * 1e-3;
  const design::DesignResult d = design::design_preview_servo(spec);
  cfg.preview = design::to_firmware_gains<Scalar>(d, spec);
  if (design_out != nullptr) *design_out = d;
  return cfg;
}

TraceRow make_row(const PlantRecord& p, const fw::StepRecord& f, double flow_cmd_m3_s, double flow_shaped_m3_s) {
  TraceRow row{};
  row.t_s = p.t_s;
  row.flow_cmd_m3_s = flow_cmd_m3_s;
  row.flow_shaped_m3_s = flow_shaped_m3_s;
  row.flowmeter_m3_s = p.flowmeter_m3_s;
  row.flow_m3_s = p.flow_m3_s;
  row.omega_rad_s = p.omega_rad_s;
  row.omega_est_rad_s = static_cast<double>(f.omega_est_rad_s);
  row.omega_ref_rad_s = static_cast<double>(f.omega_ref_rad_s);
  row.id_A = p.id_A;
  row.iq_A = p.iq_A;
  row.ix_A = p.ix_A;
  row.iy_A = p.iy_A;
  row.id_ref_A = static_cast<double>(f.id_ref_A);
  row.ud_V = static_cast<double>(f.ud_V);
  row.uq_V = static_cast<double>(f.uq_V);
  row.u_dq_cmd_V = static_cast<double>(f.u_demand_V);
  row.u_limit_V = static_cast<double>(f.u_limit_V);
  row.voltage_limited = f.voltage_limited != 0U;
  row.Po_Pa = p.Po_Pa;
  row.TL_Nm = p.TL_Nm;
  row.Te_Nm = p.Te_Nm;
  row.ym_omega_rad_s = static_cast<double>(f.ym_omega_rad_s);
  row.s2 = static_cast<double>(f.s2);
  row.eps2 = static_cast<double>(f.eps2);
  row.gam2 = static_cast<double>(f.gam2);
  for (int i = 0; i < 6; ++i) row.duty[i] = static_cast<double>(f.duty[i]);
  return row;
}

RunMetrics::RunMetrics(const Scenario& sc, const plant::PlantParams& pp)
    : acc_(sc.metrics, 1.0 / pp.inverter.f_pwm_Hz) {
  if (sc.metrics.step) {
    const StepSpec& st = *sc.metrics.step;
    const double omega = plant::speed_for_flow_rad_s(pp, st.to_m3_s);
    const double mesh_period_s = 2.0 * kPi / (static_cast<double>(pp.pump.teeth) * omega);
    ripple_.emplace(st, mesh_period_s, 1.0 / pp.inverter.f_pwm_Hz);
  }
}

void RunMetrics::add(double t_s, double flow_shaped_m3_s, double flowmeter_m3_s, double id_A, double iq_A,
                     double u_dq_cmd_V, double u_limit_V, bool voltage_limited) {
  acc_.add({t_s, flow_shaped_m3_s, flowmeter_m3_s, iq_A, u_dq_cmd_V, u_limit_V, voltage_limited});
  if (ripple_) ripple_->add(t_s, flowmeter_m3_s);
  // The peak of hypot(id, iq), without a hypot in every period: id^2 + iq^2 below
  // (1 - 1e-9) peak^2 puts |i_dq| more than 5e-10 of the peak below it, far beyond the
  // few ulps of hypot's and the square's rounding, so hypot could not raise the peak
  // (fmax of the same values as before). NaN and inf go to hypot, as before.
  const double sq = id_A * id_A + iq_A * iq_A;
  if (!(sq < current_sq_gate_)) {
    max_abs_current_A_ = std::fmax(max_abs_current_A_, std::hypot(id_A, iq_A));
    current_sq_gate_ = max_abs_current_A_ * max_abs_current_A_ * (1.0 - 1e-9);
  }
}

void RunMetrics::finish(RunResult& res) const {
  res.metrics = acc_.result();
  if (ripple_) res.ripple_free_overshoot_pct = ripple_->result();
  res.max_abs_current_A = max_abs_current_A_;
}

namespace {
constexpr std::size_t kControlEverySteps = 200;  // DriveControl every 10 ms, as fuelpump-engine sends it

// The engine controller's frames for the in-process application (engine_link.hpp:
// the same encoding fuelpump-engine sends).
class EngineCommands {
 public:
  EngineCommands(core::ControllerKind controller, double horizon_s) : controller_(controller), horizon_s_(horizon_s) {}
  void control(app::FirmwareApp& fw, std::uint64_t t_us) {
    protocol::DriveControl c{};
    c.enable = true;
    c.controller = app::to_protocol_controller(controller_);
    hal::CanFrame f{};
    protocol::encode(c, control_counter_, f);
    control_counter_ = protocol::next_alive_counter(control_counter_);
    fw.on_command(f, t_us);
  }
  void fuel(app::FirmwareApp& fw, double flow_m3_s, std::uint64_t t_us) {
    hal::CanFrame f{};
    if (!hil::encode_fuel_command(flow_m3_s, horizon_s_, fuel_counter_, f)) {
      throw BadRunInput("the demanded flow " + std::to_string(flow_m3_s / app::kM3sPerLpm) +
                        " L/min is outside the FuelCommand range");
    }
    fuel_counter_ = protocol::next_alive_counter(fuel_counter_);
    fw.on_command(f, t_us);
  }

 private:
  core::ControllerKind controller_;
  double horizon_s_;
  std::uint8_t control_counter_ = 0;
  std::uint8_t fuel_counter_ = 0;
};

// The application's frames (telemetry) have nowhere to go in one process.
struct NoBus final : app::Outbox {
  void send(const hal::CanFrame&) override {}
};

core::DriveOutput<Scalar> off_output(const app::DutyCommand& d) {
  core::DriveOutput<Scalar> o{};
  for (int i = 0; i < core::kPhases; ++i) o.duty[i] = d.duty[i];
  o.enable = d.enable;
  return o;
}
}  // namespace

void finish_result(RunResult& res, const Scenario& sc, const plant::PlantParams& pp) {
  RunMetrics m(sc, pp);
  for (const TraceRow& row : res.rows) m.add(row);
  m.finish(res);
}

plant::PlantParams scenario_plant(const Scenario& sc, const RunOptions& opt, const core::DriveConfig<Scalar>& cfg) {
  plant::PlantParams pp = apply_plant_errors(opt.plant, sc.plant_errors);
  pp.inverter.f_pwm_Hz = pwm_frequency_hz(cfg);
  return pp;
}

RunResult run_closed_loop(const Scenario& sc, const RunOptions& opt) {
  RunResult res;
  const core::DriveConfig<Scalar> cfg = make_drive_config(opt, &res.design);
  const plant::PlantParams pp = scenario_plant(sc, opt, cfg);
  std::optional<plant::Plant> plant_holder;
  try {
    plant_holder.emplace(pp);
    plant_holder->reset_steady(sc.start_flow_m3_s);
  } catch (const std::invalid_argument& e) {  // the scenario's errors or start flow beyond the plant's ranges
    throw BadRunInput(sc.source_path + ": " + e.what());
  }
  plant::Plant& plant = *plant_holder;
  // the scenario's [[faults]]: around the plant, never inside it (fault_injection.hpp)
  plant::FaultInjector injector(sc.faults);

  // The preview horizon in double, as the engine controller sends it.
  const double pwm_hz = pwm_frequency_hz(cfg);
  const double preview_s = static_cast<double>(res.design.preview_steps) * static_cast<double>(cfg.slow_divider) / pwm_hz;
  // The one application, with this loop as its board: the sensor sample of each
  // period from the plant, the commands as the engine controller sends them
  // (frames through the E2E receiver, rounded as FuelCommand carries them), the
  // plant's simulated time as its clock. So the supervisor (sensor gate, command
  // timeouts, faults) is in every closed-loop run, exactly as in HIL and on the MCU.
  if (opt.arith == app::Arith::kFixed) {
    // every constant of the configuration must fit its fixed-point format
    core::fixed::FixedDrive probe;
    probe.configure(cfg);
    if (!probe.counters().config.clean()) {
      throw BadRunInput(sc.source_path + ": the configuration does not fit the fixed-point formats (" +
                        std::to_string(probe.counters().config.total()) +
                        " constants out of range, docs/fixed_point.md); run it with --arith float");
    }
  }
  app::AppConfig ac;
  ac.drive = cfg;
  ac.arith = opt.arith;
  ac.limits.overspeed_rad_s = opt.overspeed_rad_s;
  app::FirmwareApp fw;
  fw.configure(ac);
  EngineCommands engine(opt.controller, preview_s);
  const auto period_us = static_cast<std::uint64_t>(std::llround(1e6 / pwm_hz));
  engine.control(fw, 0);

  const double tf = plant.pwm_period_s();
  const auto steps = static_cast<std::size_t>(std::llround(sc.duration_s / tf));
  ShapedReference shaped(sc.start_flow_m3_s, tf, static_cast<double>(cfg.shaping_time_constant_s));

  const std::string ctrl = controller_name(opt.controller);
  NoBus outbox;
  if (opt.trace_csv != nullptr) write_trace_header(*opt.trace_csv);
  if (opt.keep_rows) res.rows.reserve(steps + 1);
  // a row (the plant's outputs, every telemetry field converted) only for a trace that keeps or writes it
  const bool rows_wanted = opt.keep_rows || opt.trace_csv != nullptr;
  RunMetrics metrics(sc, pp);
  for (std::size_t k = 0; k <= steps; ++k) {
    injector.apply(plant);
    const plant::SensorSample s = injector.sample(plant);
    const double raw = sc.flow_command_m3_s(s.t_s);
    const core::SensorInputs<Scalar> in = to_firmware(s);
    const std::uint64_t t_us = static_cast<std::uint64_t>(k) * period_us;
    // the engine controller: the demand for the next slow tick on the period that
    // ends the slow period (this one, when the drive's tick count says so), and
    // DriveControl every 10 ms
    if (k > 0 && k % kControlEverySteps == 0) engine.control(fw, t_us);
    if (fw.state() != protocol::DriveState::kRunning || fw.run_steps() % cfg.slow_divider == cfg.slow_divider - 1U) {
      engine.fuel(fw, sc.flow_command_m3_s(s.t_s + preview_s), t_us);
    }
    app::DutyCommand duties{};
    fw.fast_step(in, 0U, t_us, outbox, duties);
    const core::DriveOutput<Scalar> out = fw.last_step_ran() ? fw.last_output() : off_output(duties);
    if (opt.on_step) opt.on_step(in, fw.last_command(), out, fw.drive().telemetry());
    if (opt.on_period) opt.on_period(fw, plant);
    if (rows_wanted) {
      fuelpump::fw::StepRecord fr = fuelpump::fw::step_record(fw, static_cast<std::uint32_t>(k));
      for (int i = 0; i < core::kPhases; ++i) fr.duty[i] = out.duty[i];  // what the plant gets, stepped or not
      const TraceRow row = make_row(plant_record(plant), fr, raw, shaped.value());
      metrics.add(row);
      if (opt.trace_csv != nullptr) write_trace_row(*opt.trace_csv, row, ctrl);
      if (opt.keep_rows) res.rows.push_back(row);
    } else {  // the fields of the row the metrics read, from where make_row takes them
      const plant::PlantState& ps = plant.state();
      const app::ArithDrive& d = fw.drive();
      metrics.add(ps.t_s, shaped.value(), ps.flowmeter_m3_s, ps.id_A, ps.iq_A, static_cast<double>(d.u_demand_V()),
                  static_cast<double>(d.u_limit_V()), d.voltage_limited());
    }
    if (k == steps) break;
    plant::InverterCommand ic;
    for (std::size_t i = 0; i < 6; ++i) ic.duty[i] = static_cast<double>(out.duty[i]);
    ic.enable = out.enable;
    try {
      plant.step(ic);
    } catch (const plant::PlantStateError& e) {
      throw BadRunInput(sc.source_path + ": " + e.what());
    }
    shaped.advance(raw);
  }
  res.duty_clamps = plant.counters().duty_clamps;
  res.safe_stops = fw.counters().safe_stops;
  res.fault_flags = fw.fault_flags();
  res.arith = opt.arith;
  if (opt.arith == app::Arith::kFixed) {
    res.fixed_counters = fw.drive().fixed_drive().fixed().counters();
    res.fixed_boundary_counter = fw.drive().fixed_drive().boundary_counter();
  }
  metrics.finish(res);
  return res;
}

std::string run_json(const RunResult& r, const std::string& case_id, const std::string& scenario_name,
                     const std::string& controller) {
  const double preview_ms = static_cast<double>(r.design.preview_steps) * 0.5;  // slow period 0.5 ms
  std::string j = metrics_json(r.metrics, case_id, controller, preview_ms,
                      {{"scenario", scenario_name},
                       {"overshoot_ripple_free_pct", r.ripple_free_overshoot_pct},
                       {"duty_clamps", static_cast<unsigned long long>(r.duty_clamps)},
                       {"peak_current_A", r.max_abs_current_A},
                       {"riccati_residual", r.design.riccati_residual},
                       {"arith", app::arith_name(r.arith)}});
  // "saturation": the fixed drive's arithmetic events per stage (null for float)
  std::string sat = "null";
  if (r.fixed_counters) {
    const core::fixed::FixedDriveCounters& n = *r.fixed_counters;
    const auto one = [](const core::fixed::SatCounter& c) {
      return "{\"saturated\": " + std::to_string(c.saturated) + ", \"div_by_zero\": " + std::to_string(c.div_by_zero) +
             ", \"nan_input\": " + std::to_string(c.nan_input) + ", \"domain\": " + std::to_string(c.domain) + "}";
    };
    sat = "{\"config\": " + one(n.config) + ", \"measure\": " + one(n.measure) + ", \"observer\": " + one(n.observer) +
          ", \"delay\": " + one(n.delay) + ", \"current_loop\": " + one(n.current_loop) + ", \"xy\": " + one(n.xy) +
          ", \"modulator\": " + one(n.modulator) + ", \"reference\": " + one(n.reference) +
          ", \"slow_loop\": " + one(n.slow_loop) +
          ", \"float_boundary\": " + one(r.fixed_boundary_counter ? *r.fixed_boundary_counter : core::fixed::SatCounter{}) +
          ", \"total\": " + std::to_string(n.total()) + "}";
  }
  j.insert(j.size() - 1, ", \"saturation\": " + sat);  // metrics_json's one object: before its closing brace
  return j;
}

void write_trace_header(std::ostream& os) {
  os << "t_s,controller,flow_cmd_lpm,flow_shaped_lpm,flowmeter_lpm,flow_lpm,omega_rpm,omega_est_rpm,omega_ref_rpm,"
        "id_A,iq_A,ix_A,iy_A,id_ref_A,ud_V,uq_V,u_dq_cmd_V,u_limit_V,voltage_limited,Po_MPa,TL_Nm,Te_Nm,"
        "d_a1,d_b1,d_c1,d_a2,d_b2,d_c2,ym_omega_rpm,s2,eps2,gam2\n";
}

void write_trace_row(std::ostream& os, const TraceRow& w, const std::string& controller) {
  // One line in a buffer on the stack, two writes (the controller's name between): no
  // string per number, no stream formatting; the text of format_number for each.
  char head[kNumberChars + 1];
  char* h = write_number(head, w.t_s);
  *h++ = ',';
  os.write(head, h - head);
  os.write(controller.data(), static_cast<std::streamsize>(controller.size()));
  char line[32 * (kNumberChars + 1) + 2];
  char* p = line;
  const auto put = [&p](double v) {
    *p++ = ',';
    p = write_number(p, v);
  };
  put(m3_s_to_lpm(w.flow_cmd_m3_s));
  put(m3_s_to_lpm(w.flow_shaped_m3_s));
  put(m3_s_to_lpm(w.flowmeter_m3_s));
  put(m3_s_to_lpm(w.flow_m3_s));
  put(w.omega_rad_s * kRadSToRpm);
  put(w.omega_est_rad_s * kRadSToRpm);
  put(w.omega_ref_rad_s * kRadSToRpm);
  put(w.id_A);
  put(w.iq_A);
  put(w.ix_A);
  put(w.iy_A);
  put(w.id_ref_A);
  put(w.ud_V);
  put(w.uq_V);
  put(w.u_dq_cmd_V);
  put(w.u_limit_V);
  *p++ = ',';
  *p++ = w.voltage_limited ? '1' : '0';
  put(w.Po_Pa * 1e-6);
  put(w.TL_Nm);
  put(w.Te_Nm);
  for (double d : w.duty) put(d);
  put(w.ym_omega_rad_s * kRadSToRpm);
  put(w.s2);
  put(w.eps2);
  put(w.gam2);
  *p++ = '\n';
  os.write(line, p - line);
}

void write_trace_csv(std::ostream& os, const RunResult& r, const std::string& controller) {
  write_trace_header(os);
  for (const TraceRow& w : r.rows) write_trace_row(os, w, controller);
}

}  // namespace fuelpump::sim
