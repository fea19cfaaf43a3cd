#include "fuelpump/plant/params.hpp"

#include "fuelpump/plant/det_math.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <istream>
#include <limits>
#include <set>
#include <sstream>
#include <string>

namespace fuelpump::plant {

namespace {
constexpr double kDegToRad = kPi / 180.0;
// RK4 on a real negative eigenvalue is stable for h |lambda| < 2.785; keep a margin.
constexpr double kRk4StableLimit = 2.5;
// Largest slope of the regularised orifice relative to K / sqrt(dp_tr) (pump.hpp).
constexpr double kOrificeSlopeAtZero = 1.25;
constexpr int kMaxThetaBits = 32;
}  // namespace

PumpGeometry pump_geometry(const PumpParams& p) {
  PumpGeometry g{};
  const double z = static_cast<double>(p.teeth);
  const double alpha = p.pressure_angle_deg * kDegToRad;
  g.Rc_m = 0.5 * p.centre_distance_m;
  g.Ra_m = p.addendum_radius_m;
  // libm-free where a value reaches the simulation (det_math.hpp: same bits on every machine)
  const double cos_alpha = det_sin_cos(alpha).c;
  g.Rb_m = 0.5 * p.module_m * z * cos_alpha;
  g.Pb_m = kPi * p.module_m * cos_alpha;
  g.alpha_w_rad = std::acos(g.Rb_m / g.Rc_m);  // reported only
  const double cos_w = g.Rb_m / g.Rc_m;
  g.sin_alpha_w = std::sqrt(1.0 - cos_w * cos_w);
  g.pitch_angle_rad = kTwoPi / z;
  g.Bw_m = p.tooth_width_m;
  g.displacement_m3_rad = g.Bw_m * (g.Ra_m * g.Ra_m - g.Rc_m * g.Rc_m - g.Pb_m * g.Pb_m / 12.0);
  return g;
}

namespace {
void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("plant parameters: " + what);
}
bool positive(double v) { return std::isfinite(v) && v > 0.0; }
bool non_negative(double v) { return std::isfinite(v) && v >= 0.0; }
}  // namespace

void validate_params(const PlantParams& p) {
  const MotorParams& m = p.motor;
  require(positive(m.R_ohm), "motor.R_ohm must be > 0");
  require(positive(m.L_H), "motor.L_H must be > 0");
  require(positive(m.Lz_H), "motor.Lz_H must be > 0");
  require(positive(m.psi_Wb), "motor.psi_Wb must be > 0");
  require(positive(m.J_kg_m2), "motor.J_kg_m2 must be > 0");
  require(non_negative(m.B_Nm_s), "motor.B_Nm_s must be >= 0");
  require(m.pole_pairs >= 1, "motor.pole_pairs must be >= 1");

  const PumpParams& pu = p.pump;
  require(pu.teeth >= 3, "pump.teeth must be >= 3");
  require(positive(pu.module_m), "pump.module_m must be > 0");
  require(positive(pu.tooth_width_m), "pump.tooth_width_m must be > 0");
  require(positive(pu.pressure_angle_deg) && pu.pressure_angle_deg < 90.0,
          "pump.pressure_angle_deg must be in (0, 90)");
  require(positive(pu.eta1) && pu.eta1 <= 1.0, "pump.eta1 must be in (0, 1]");
  require(positive(pu.eta2) && pu.eta2 <= 1.0, "pump.eta2 must be in (0, 1]");
  const PumpGeometry g = pump_geometry(pu);
  require(positive(pu.centre_distance_m) && g.Rb_m < g.Rc_m,
          "pump.centre_distance_m / 2 must exceed the base radius");
  require(positive(pu.addendum_radius_m) && g.Ra_m > g.Rc_m,
          "pump.addendum_radius_m must exceed centre_distance_m / 2");
  require(g.displacement_m3_rad > 0.0, "pump geometry gives a non-positive displacement");

  const HydraulicParams& h = p.hydraulics;
  require(positive(h.Cd), "hydraulics.Cd must be > 0");
  require(positive(h.rho_kg_m3), "hydraulics.rho_kg_m3 must be > 0");
  require(std::isfinite(h.Pt_Pa), "hydraulics.Pt_Pa must be finite");
  require(std::isfinite(h.Pi_Pa), "hydraulics.Pi_Pa must be finite");
  require(positive(h.At_m2), "hydraulics.At_m2 must be > 0");
  require(positive(h.Ao_m2), "hydraulics.Ao_m2 must be > 0");
  require(positive(h.orifice_transition_Pa), "hydraulics.orifice_transition_Pa must be > 0");
  require(non_negative(h.V_outlet_m3), "hydraulics.V_outlet_m3 must be >= 0 (0 = algebraic outlet)");
  require(positive(h.bulk_modulus_Pa), "hydraulics.bulk_modulus_Pa must be > 0");

  require(positive(p.flowmeter.tau_s), "flowmeter.tau_s must be > 0");
  require(positive(p.inverter.vdc_V), "inverter.vdc_V must be > 0");
  require(positive(p.inverter.f_pwm_Hz), "inverter.f_pwm_Hz must be > 0");
  require(non_negative(p.inverter.t_dead_s) && p.inverter.t_dead_s * p.inverter.f_pwm_Hz < 0.5,
          "inverter.t_dead_s must be >= 0 and below half a PWM period");
  require(p.sensors.theta_bits >= 0 && p.sensors.theta_bits <= kMaxThetaBits,
          "sensors.theta_bits must be in [0, 32]");
  require(non_negative(p.sensors.current_noise_A), "sensors.current_noise_A must be >= 0");
  require(non_negative(p.sensors.vdc_noise_V), "sensors.vdc_noise_V must be >= 0");
  require(non_negative(p.sensors.flow_noise_m3_s), "sensors.flow_noise_m3_s must be >= 0");
  require(p.integration.substeps_per_pwm >= 1, "integration.substeps_per_pwm must be >= 1");

  // RK4 stability of the fastest real modes with the chosen step.
  const double step_s = 1.0 / (p.inverter.f_pwm_Hz * static_cast<double>(p.integration.substeps_per_pwm));
  const double lambda_xy = m.R_ohm / m.Lz_H;
  const double lambda_dq = m.R_ohm / m.L_H;
  const double lambda_fm = 1.0 / p.flowmeter.tau_s;
  require(step_s * lambda_xy < kRk4StableLimit && step_s * lambda_dq < kRk4StableLimit &&
              step_s * lambda_fm < kRk4StableLimit,
          "RK4 step too long for R/Lz, R/L or 1/tau: raise integration.substeps_per_pwm");
  if (h.V_outlet_m3 > 0.0) {
    const double k_per_area = h.Cd * std::sqrt(2.0 / h.rho_kg_m3);
    const double slope = kOrificeSlopeAtZero * k_per_area * (h.At_m2 + h.Ao_m2) /
                         std::sqrt(h.orifice_transition_Pa);
    const double lambda_po = h.bulk_modulus_Pa / h.V_outlet_m3 * slope;
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "RK4 step %.3g s too long for the outlet-pressure mode (%.3g 1/s, h*lambda = %.3g >= %.3g): "
                  "raise integration.substeps_per_pwm, hydraulics.V_outlet_m3 or "
                  "hydraulics.orifice_transition_Pa, or set V_outlet_m3 = 0",
                  step_s, lambda_po, step_s * lambda_po, kRk4StableLimit);
    require(step_s * lambda_po < kRk4StableLimit, buf);
  }
}

PlantParams case_2_1_params(PlantParams nominal) {
  const double f = 1.0 + paper::kCase2RelativeError;
  nominal.motor.R_ohm *= f;
  nominal.motor.L_H *= f;
  nominal.motor.J_kg_m2 *= f;
  nominal.motor.B_Nm_s *= f;
  nominal.motor.psi_Wb *= f;
  return nominal;
}

PlantParams case_2_2_params(PlantParams nominal) {
  const double f = 1.0 - paper::kCase2RelativeError;
  nominal.motor.R_ohm *= f;
  nominal.motor.L_H *= f;
  nominal.motor.J_kg_m2 *= f;
  nominal.motor.B_Nm_s *= f;
  nominal.motor.psi_Wb += paper::kCase22FluxError_Wb;
  return nominal;
}

// ---------------------------------------------------------------- loader
namespace {

enum class Kind { Real, Int, U64 };

struct Entry {
  const char* key;
  Kind kind;
  double* (*real)(PlantParams&);
  int* (*integer)(PlantParams&);
  std::uint64_t* (*u64)(PlantParams&);
};

#define FUELPUMP_REAL(KEY, FIELD) \
  Entry{KEY, Kind::Real, [](PlantParams& p) -> double* { return &p.FIELD; }, nullptr, nullptr}
#define FUELPUMP_INT(KEY, FIELD) \
  Entry{KEY, Kind::Int, nullptr, [](PlantParams& p) -> int* { return &p.FIELD; }, nullptr}
#define FUELPUMP_U64(KEY, FIELD) \
  Entry{KEY, Kind::U64, nullptr, nullptr, [](PlantParams& p) -> std::uint64_t* { return &p.FIELD; }}

const Entry kEntries[] = {
    FUELPUMP_REAL("motor.R_ohm", motor.R_ohm),
    FUELPUMP_REAL("motor.L_H", motor.L_H),
    FUELPUMP_REAL("motor.Lz_H", motor.Lz_H),
    FUELPUMP_REAL("motor.psi_Wb", motor.psi_Wb),
    FUELPUMP_REAL("motor.J_kg_m2", motor.J_kg_m2),
    FUELPUMP_REAL("motor.B_Nm_s", motor.B_Nm_s),
    FUELPUMP_INT("motor.pole_pairs", motor.pole_pairs),
    FUELPUMP_INT("pump.teeth", pump.teeth),
    FUELPUMP_REAL("pump.module_m", pump.module_m),
    FUELPUMP_REAL("pump.tooth_width_m", pump.tooth_width_m),
    FUELPUMP_REAL("pump.centre_distance_m", pump.centre_distance_m),
    FUELPUMP_REAL("pump.addendum_radius_m", pump.addendum_radius_m),
    FUELPUMP_REAL("pump.pressure_angle_deg", pump.pressure_angle_deg),
    FUELPUMP_REAL("pump.eta1", pump.eta1),
    FUELPUMP_REAL("pump.eta2", pump.eta2),
    FUELPUMP_REAL("hydraulics.Cd", hydraulics.Cd),
    FUELPUMP_REAL("hydraulics.rho_kg_m3", hydraulics.rho_kg_m3),
    FUELPUMP_REAL("hydraulics.Pt_Pa", hydraulics.Pt_Pa),
    FUELPUMP_REAL("hydraulics.Pi_Pa", hydraulics.Pi_Pa),
    FUELPUMP_REAL("hydraulics.At_m2", hydraulics.At_m2),
    FUELPUMP_REAL("hydraulics.Ao_m2", hydraulics.Ao_m2),
    FUELPUMP_REAL("hydraulics.orifice_transition_Pa", hydraulics.orifice_transition_Pa),
    FUELPUMP_REAL("hydraulics.V_outlet_m3", hydraulics.V_outlet_m3),
    FUELPUMP_REAL("hydraulics.bulk_modulus_Pa", hydraulics.bulk_modulus_Pa),
    FUELPUMP_REAL("flowmeter.tau_s", flowmeter.tau_s),
    FUELPUMP_REAL("inverter.vdc_V", inverter.vdc_V),
    FUELPUMP_REAL("inverter.f_pwm_Hz", inverter.f_pwm_Hz),
    FUELPUMP_REAL("inverter.t_dead_s", inverter.t_dead_s),
    FUELPUMP_INT("sensors.theta_bits", sensors.theta_bits),
    FUELPUMP_REAL("sensors.current_noise_A", sensors.current_noise_A),
    FUELPUMP_REAL("sensors.vdc_noise_V", sensors.vdc_noise_V),
    FUELPUMP_REAL("sensors.flow_noise_m3_s", sensors.flow_noise_m3_s),
    FUELPUMP_U64("sensors.seed", sensors.seed),
    FUELPUMP_INT("integration.substeps_per_pwm", integration.substeps_per_pwm),
};

#undef FUELPUMP_REAL
#undef FUELPUMP_INT
#undef FUELPUMP_U64

std::string trim(const std::string& s) {
  const char* ws = " \t\r\n";
  const std::size_t b = s.find_first_not_of(ws);
  if (b == std::string::npos) return std::string();
  const std::size_t e = s.find_last_not_of(ws);
  return s.substr(b, e - b + 1);
}

[[noreturn]] void fail(const std::string& source, std::size_t line, const std::string& what) {
  throw ParamsError(source + ":" + std::to_string(line) + ": " + what);
}

}  // namespace

PlantParams parse_plant_params(std::istream& in, const std::string& source_name, const PlantParams& base) {
  PlantParams p = base;
  std::set<std::string> seen;
  std::string raw;
  std::size_t line_no = 0;
  while (std::getline(in, raw)) {
    ++line_no;
    const std::size_t hash = raw.find('#');
    const std::string line = trim(hash == std::string::npos ? raw : raw.substr(0, hash));
    if (line.empty()) continue;
    const std::size_t eq = line.find('=');
    if (eq == std::string::npos) fail(source_name, line_no, "expected 'key = value', got '" + line + "'");
    const std::string key = trim(line.substr(0, eq));
    const std::string value = trim(line.substr(eq + 1));
    const Entry* entry = nullptr;
    for (const Entry& e : kEntries) {
      if (key == e.key) entry = &e;
    }
    if (entry == nullptr) fail(source_name, line_no, "unknown key '" + key + "'");
    if (!seen.insert(key).second) fail(source_name, line_no, "key '" + key + "' given twice");
    if (value.empty()) fail(source_name, line_no, "no value for '" + key + "'");
    errno = 0;
    char* end = nullptr;
    switch (entry->kind) {
      case Kind::Real: {
        const double v = std::strtod(value.c_str(), &end);
        if (end == value.c_str() || *end != '\0' || errno == ERANGE || !std::isfinite(v))
          fail(source_name, line_no, "'" + value + "' is not a finite number (key '" + key + "')");
        *entry->real(p) = v;
        break;
      }
      case Kind::Int: {
        const long v = std::strtol(value.c_str(), &end, 10);
        if (end == value.c_str() || *end != '\0' || errno == ERANGE || v < std::numeric_limits<int>::min() ||
            v > std::numeric_limits<int>::max())
          fail(source_name, line_no, "'" + value + "' is not an integer (key '" + key + "')");
        *entry->integer(p) = static_cast<int>(v);
        break;
      }
      case Kind::U64: {
        if (value[0] == '-') fail(source_name, line_no, "'" + value + "' is not an unsigned integer (key '" + key + "')");
        const unsigned long long v = std::strtoull(value.c_str(), &end, 10);
        if (end == value.c_str() || *end != '\0' || errno == ERANGE)
          fail(source_name, line_no, "'" + value + "' is not an unsigned integer (key '" + key + "')");
        *entry->u64(p) = static_cast<std::uint64_t>(v);
        break;
      }
    }
  }
  try {
    validate_params(p);
  } catch (const std::invalid_argument& e) {
    throw ParamsError(source_name + ": " + e.what());
  }
  return p;
}

PlantParams load_plant_params(const std::string& path, const PlantParams& base) {
  std::ifstream f(path);
  if (!f) throw ParamsError(path + ": cannot open parameter file");
  return parse_plant_params(f, path, base);
}

std::string format_plant_params(const PlantParams& params) {
  PlantParams p = params;  // accessors take a mutable reference
  std::string out;
  char buf[128];
  for (const Entry& e : kEntries) {
    switch (e.kind) {
      case Kind::Real: {
        // Shortest of %.15g / %.17g that reads back to the same double.
        const double v = *e.real(p);
        char num[40];
        std::snprintf(num, sizeof num, "%.15g", v);
        if (std::strtod(num, nullptr) != v) std::snprintf(num, sizeof num, "%.17g", v);
        std::snprintf(buf, sizeof buf, "%s = %s\n", e.key, num);
        break;
      }
      case Kind::Int:
        std::snprintf(buf, sizeof buf, "%s = %d\n", e.key, *e.integer(p));
        break;
      case Kind::U64:
        std::snprintf(buf, sizeof buf, "%s = %llu\n", e.key, static_cast<unsigned long long>(*e.u64(p)));
        break;
    }
    out += buf;
  }
  return out;
}

}  // namespace fuelpump::plant
