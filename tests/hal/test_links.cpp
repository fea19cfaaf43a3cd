// The meeting point: the application's protocol_link.hpp and hal's plant_link.hpp, and the claim they exist
// for: a lockstep HIL loop over the bus is bit-identical to the in-process loop.
// (The test may include the plant's headers; hal/ itself never does.)
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>

#include "fuelpump/core/drive.hpp"
#include "fuelpump/app/protocol_link.hpp"
#include "fuelpump/hal/plant_link.hpp"
#include "fuelpump/hal/udp_bus.hpp"
#include "fuelpump/plant/params.hpp"
#include "fuelpump/plant/plant.hpp"
#include "fuelpump/protocol/protocol.hpp"

namespace fh = fuelpump::hal;
namespace fa = fuelpump::app;
namespace fp = fuelpump::protocol;
namespace core = fuelpump::core;
namespace plant = fuelpump::plant;
using fh::CanFrame;

namespace {

std::uint32_t bits(float f) {
  std::uint32_t u = 0;
  std::memcpy(&u, &f, 4);
  return u;
}

std::uint64_t bits(double d) {
  std::uint64_t u = 0;
  std::memcpy(&u, &d, 8);
  return u;
}

struct Loop {
  core::DriveConfig<float> cfg{};
  plant::Plant plant;
  core::Drive<float> drive;

  static plant::PlantParams params(const core::DriveConfig<float>& c) {
    plant::PlantParams p{};
    p.inverter.f_pwm_Hz = 1.0 / static_cast<double>(c.pwm_period_s);
    return p;
  }
  explicit Loop(core::ControllerKind k) : cfg(config(k)), plant(params(cfg)) {
    plant.reset_steady(40.0 * plant::kM3sPerLpm);
    drive.configure(cfg);
    core::SensorInputs<float> first{};
    fa::to_sensor_inputs(fh::to_sensor_frame(plant.sample(), 0), first);
    drive.reset_steady(static_cast<float>(40.0 * plant::kM3sPerLpm), first);
  }
  static core::DriveConfig<float> config(core::ControllerKind k) {
    core::DriveConfig<float> c{};
    c.controller = k;
    return c;
  }
};

core::DriveCommand<float> command_at(std::size_t k) {
  const double lpm = k < 400 ? 40.0 : 50.0;  // a step in the demand
  return core::DriveCommand<float>{static_cast<float>(lpm * plant::kM3sPerLpm), true};
}

}  // namespace

TEST(FirmwareLink, ConversionsAndUnits) {
  fp::SensorFrame f{};
  for (int i = 0; i < 6; ++i) f.i_phase_A[i] = static_cast<float>(i) - 2.5F;
  f.theta_m_rad = 1.25F;
  f.vdc_V = 270.0F;
  f.flowmeter_m3_s = 9e-4F;
  core::SensorInputs<float> in{};
  fa::to_sensor_inputs(f, in);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(bits(in.i_phase_A[i]), bits(f.i_phase_A[i]));
  EXPECT_EQ(bits(in.theta_m_rad), bits(f.theta_m_rad));
  EXPECT_EQ(bits(in.flowmeter_m3_s), bits(f.flowmeter_m3_s));

  core::DriveOutput<float> out{};
  for (int i = 0; i < 6; ++i) out.duty[i] = 0.1F * static_cast<float>(i);
  out.enable = true;
  const fp::PwmCommand p = fa::to_pwm_command(out, 7, 6);
  EXPECT_EQ(p.frame_counter, 7U);
  EXPECT_EQ(p.sensor_counter, 6U);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(bits(p.duty[i]), bits(out.duty[i]));
  EXPECT_TRUE(p.enable);

  const core::DriveCommand<float> c = fa::to_drive_command<float>(fp::FuelCommand{60.0F, 2.0F}, true);
  EXPECT_FLOAT_EQ(c.flow_at_horizon_m3_s, 1.0e-3F);  // 60 L/min = 1 L/s
  EXPECT_TRUE(c.enable);
  EXPECT_EQ(fa::to_controller_kind(fp::Controller::kSmc), core::ControllerKind::kSmc);
  EXPECT_EQ(fa::to_protocol_controller(core::ControllerKind::kPasmc), fp::Controller::kPasmc);

  core::DriveTelemetry<float> tel{};
  tel.omega_rad_s = 628.3185307F;  // 6000 rpm
  tel.shaped_flow_m3_s = 56.0F / 60000.0F;
  tel.id_A = -1.5F;
  tel.iq_A = 23.0F;
  const fp::TelemetryFlow tf = fa::to_telemetry_flow(tel, 9e-4F);
  EXPECT_NEAR(static_cast<double>(tf.speed_rpm), 6000.0, 0.01);
  EXPECT_NEAR(static_cast<double>(tf.shaped_flow_lpm), 56.0, 1e-4);
  EXPECT_NEAR(static_cast<double>(tf.flowmeter_lpm), 54.0, 1e-4);
  const fp::TelemetryCurrents tc = fa::to_telemetry_currents(tel);
  EXPECT_EQ(tc.id_A, -1.5F);
  EXPECT_EQ(tc.iq_A, 23.0F);
}

TEST(PlantLink, ConversionsWithThePlantsOwnTypes) {
  plant::SensorSample s{};
  s.t_s = 0.00125;
  for (std::size_t i = 0; i < 6; ++i) s.i_phase_A[i] = 0.1 * static_cast<double>(i) + 1e-9;
  s.theta_m_rad = 6.28318530717958;  // just below 2 pi; rounds to 2 pi in float32
  s.vdc_V = 270.000001;
  s.flowmeter_m3_s = 9.33333333e-4;
  const fp::SensorFrame f = fh::to_sensor_frame(s, 11);
  EXPECT_EQ(f.frame_counter, 11U);
  EXPECT_EQ(f.time_ns, 1250000U);
  for (std::size_t i = 0; i < 6; ++i) EXPECT_EQ(bits(f.i_phase_A[i]), bits(static_cast<float>(s.i_phase_A[i])));
  EXPECT_EQ(bits(f.theta_m_rad), bits(static_cast<float>(s.theta_m_rad)));
  EXPECT_EQ(fh::ns_from_seconds(-1.0), 0U);

  fp::PwmCommand p{};
  p.duty[0] = 0.3F;
  p.duty[5] = 1.5F;
  p.enable = true;
  plant::InverterCommand ic;
  fh::to_inverter_command(p, ic);
  EXPECT_EQ(bits(ic.duty[0]), bits(static_cast<double>(0.3F)));
  EXPECT_EQ(ic.duty[5], 1.5) << "passed on; the plant clamps";
  EXPECT_TRUE(ic.enable);
}

// The in-process loop (as tools/sim runs it) against the same loop through
// SensorFrame / PwmCommand frames on a UDP bus pair in lockstep: every duty and
// the final plant state agree to the bit.
TEST(LockstepHil, BitIdenticalToInProcessSimulation) {
  for (core::ControllerKind k : {core::ControllerKind::kPi, core::ControllerKind::kSmc}) {
    SCOPED_TRACE(static_cast<int>(k));
    Loop direct(k);
    Loop hil(k);
    fh::UdpEndpoint ep;
    std::string err;
    auto plant_bus = fh::UdpBus::open(ep, {}, &err);
    ASSERT_NE(plant_bus, nullptr) << err;
    auto fw_bus = fh::UdpBus::open(ep, {}, &err);
    ASSERT_NE(fw_bus, nullptr) << err;
    ASSERT_TRUE(plant_bus->add_peer(fw_bus->local_port()));
    ASSERT_TRUE(fw_bus->add_peer(plant_bus->local_port()));

    constexpr std::size_t kSteps = 1000;
    std::uint32_t fw_counter = 0;
    for (std::size_t n = 0; n < kSteps; ++n) {
      const core::DriveCommand<float> cmd = command_at(n);
      // in-process, exactly as tools/sim/closed_loop.cpp
      const plant::SensorSample s = direct.plant.sample();
      core::SensorInputs<float> in{};
      for (std::size_t i = 0; i < 6; ++i) in.i_phase_A[i] = static_cast<float>(s.i_phase_A[i]);
      in.theta_m_rad = static_cast<float>(s.theta_m_rad);
      in.vdc_V = static_cast<float>(s.vdc_V);
      in.flowmeter_m3_s = static_cast<float>(s.flowmeter_m3_s);
      core::DriveOutput<float> out{};
      direct.drive.step(in, cmd, out);
      plant::InverterCommand ic;
      for (std::size_t i = 0; i < 6; ++i) ic.duty[i] = static_cast<double>(out.duty[i]);
      ic.enable = out.enable;
      direct.plant.step(ic);

      // plant process: sample -> SensorFrame -> bus
      CanFrame f;
      fp::encode(fh::to_sensor_frame(hil.plant.sample(), static_cast<std::uint32_t>(n)), f);
      ASSERT_TRUE(plant_bus->send(f));
      // firmware process: bus -> SensorFrame -> step -> PwmCommand -> bus
      CanFrame rx;
      ASSERT_EQ(fw_bus->receive(&rx, 1, 2000000), 1);
      fp::SensorFrame sf{};
      ASSERT_EQ(fp::decode(rx, sf), fp::RxStatus::kOk);
      core::SensorInputs<float> hin{};
      fa::to_sensor_inputs(sf, hin);
      core::DriveOutput<float> hout{};
      hil.drive.step(hin, cmd, hout);
      fp::encode(fa::to_pwm_command(hout, fw_counter++, sf.frame_counter), f);
      ASSERT_TRUE(fw_bus->send(f));
      // plant process: bus -> PwmCommand -> step
      ASSERT_EQ(plant_bus->receive(&rx, 1, 2000000), 1);
      fp::PwmCommand pc{};
      ASSERT_EQ(fp::decode(rx, pc), fp::RxStatus::kOk);
      ASSERT_EQ(pc.sensor_counter, n);
      plant::InverterCommand hic;
      fh::to_inverter_command(pc, hic);
      hil.plant.step(hic);

      for (std::size_t i = 0; i < 6; ++i) ASSERT_EQ(bits(hic.duty[i]), bits(ic.duty[i])) << "step " << n;
    }
    const plant::PlantState& a = direct.plant.state();
    const plant::PlantState& b = hil.plant.state();
    EXPECT_EQ(bits(a.id_A), bits(b.id_A));
    EXPECT_EQ(bits(a.iq_A), bits(b.iq_A));
    EXPECT_EQ(bits(a.omega_m_rad_s), bits(b.omega_m_rad_s));
    EXPECT_EQ(bits(a.theta_m_rad), bits(b.theta_m_rad));
    EXPECT_EQ(bits(a.flowmeter_m3_s), bits(b.flowmeter_m3_s));
    EXPECT_GT(a.omega_m_rad_s, 100.0) << "the loop actually ran the pump";
  }
}
