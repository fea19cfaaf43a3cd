#include "fuelpump/rtloop/synthetic_stream.hpp"

#include <cmath>
#include <cstring>

namespace fuelpump::rtloop {

namespace {

constexpr double kTwoPi = 6.283185307179586;

core::PumpModel<double> to_double(const core::PumpModel<float>& p) {
  core::PumpModel<double> d;
  d.displacement_m3_rad = static_cast<double>(p.displacement_m3_rad);
  d.Cd = static_cast<double>(p.Cd);
  d.rho_kg_m3 = static_cast<double>(p.rho_kg_m3);
  d.At_m2 = static_cast<double>(p.At_m2);
  d.Ao_m2 = static_cast<double>(p.Ao_m2);
  d.Pt_Pa = static_cast<double>(p.Pt_Pa);
  d.Pi_Pa = static_cast<double>(p.Pi_Pa);
  return d;
}

// Flow whose Eq.(11)-(12) speed is omega (the map rises monotonically above
// the 8.9 L/min leakage reversal): bisection.
double flow_for_speed(const core::FlowToSpeed<double>& map, double omega_rad_s, double near_flow_m3_s) {
  double lo = 0.5 * near_flow_m3_s;
  double hi = 2.0 * near_flow_m3_s;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (map.speed_rad_s(mid) < omega_rad_s ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

SyntheticSensorStream::SyntheticSensorStream(const core::DriveConfig<float>& cfg, double target_flow_m3_s,
                                             double vdc_V)
    : cfg_(cfg) {
  const core::PumpModel<double> pump = to_double(cfg.pump);
  const core::FlowToSpeed<double> map(pump);
  const double period_s = static_cast<double>(cfg.pwm_period_s);
  const double omega_target = map.speed_rad_s(target_flow_m3_s);
  const double steps = std::round(kTwoPi / (omega_target * period_s));
  op_.steps_per_revolution = static_cast<std::size_t>(steps);
  op_.omega_rad_s = kTwoPi / (steps * period_s);
  op_.flow_m3_s = flow_for_speed(map, op_.omega_rad_s, target_flow_m3_s);
  const double dp_Pa = map.outlet_pressure_Pa(op_.flow_m3_s, pump) - pump.Pi_Pa;
  const core::MotorModel<float>& m = cfg.motor;
  op_.load_torque_Nm = pump.displacement_m3_rad * dp_Pa + static_cast<double>(m.B_Nms) * op_.omega_rad_s;
  op_.iq_A = op_.load_torque_Nm / static_cast<double>(m.torque_constant_Nm_A());
  op_.id_A = 0.0;
  op_.vdc_V = vdc_V;
  table_.resize(op_.steps_per_revolution);
  tabulate();
}

void SyntheticSensorStream::set_id(double id_A) {
  op_.id_A = id_A;
  tabulate();
}

void SyntheticSensorStream::tabulate() {
  using A = core::PhaseAngles<double>;
  const double pole_pairs = static_cast<double>(cfg_.motor.pole_pairs);
  const double step_rad = kTwoPi / static_cast<double>(op_.steps_per_revolution);
  for (std::size_t k = 0; k < table_.size(); ++k) {
    const double theta_m = step_rad * static_cast<double>(k);
    const double theta_e = pole_pairs * theta_m;
    const double c = std::cos(theta_e);
    const double s = std::sin(theta_e);
    const double i_alpha = op_.id_A * c - op_.iq_A * s;  // inverse Park
    const double i_beta = op_.id_A * s + op_.iq_A * c;
    core::SensorInputs<float>& e = table_[k];
    for (int p = 0; p < core::kPhases; ++p) {
      const std::size_t i = static_cast<std::size_t>(p);
      e.i_phase_A[i] = static_cast<float>(A::cos1[i] * i_alpha + A::sin1[i] * i_beta);
    }
    e.theta_m_rad = static_cast<float>(theta_m);
    e.vdc_V = static_cast<float>(op_.vdc_V);
    e.flowmeter_m3_s = static_cast<float>(op_.flow_m3_s);
  }
}

void prepare_drive(core::Drive<float>& drive, const core::DriveConfig<float>& cfg, SyntheticSensorStream& stream) {
  // the drive starts from the first sensor sample (currents and angle), as on the target
  const auto reset = [&] { drive.reset_steady(static_cast<float>(stream.point().flow_m3_s), stream.at(0)); };
  drive.configure(cfg);
  reset();
  core::DriveOutput<float> out{};
  drive.step(stream.at(0), stream.command(), out);
  stream.set_id(static_cast<double>(drive.telemetry().id_ref_A));
  reset();
}

const char* controller_name(core::ControllerKind k) {
  switch (k) {
    case core::ControllerKind::kPi: return "pi";
    case core::ControllerKind::kSmc: return "smc";
    case core::ControllerKind::kPasmc: return "pasmc";
  }
  return "?";
}

bool parse_controller(const char* s, core::ControllerKind& k) {
  if (std::strcmp(s, "pi") == 0) {
    k = core::ControllerKind::kPi;
  } else if (std::strcmp(s, "smc") == 0) {
    k = core::ControllerKind::kSmc;
  } else if (std::strcmp(s, "pasmc") == 0) {
    k = core::ControllerKind::kPasmc;
  } else {
    return false;
  }
  return true;
}

}  // namespace fuelpump::rtloop
