// The plant's per-step functions must not allocate (counting global operator new).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "fuelpump/plant/plant.hpp"
#include "plant_test_helpers.hpp"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace fp = fuelpump::plant;

namespace {
long run_and_count(const fp::PlantParams& params) {
  fp::Plant plant(params);
  plant.reset_steady(35.0 * fp::kM3sPerLpm);
  const long before = g_allocations.load();
  double sink = 0.0;
  for (int n = 0; n < 500; ++n) {
    const fp::SensorSample s = plant.sample();
    fp::InverterCommand cmd;
    cmd.enable = (n % 50) != 0;
    cmd.duty = fp::test::duties_for_dqxy(-30.0, 90.0, 2.0, 0.0, 4.0 * s.theta_m_rad, s.vdc_V);
    plant.step(cmd);
    plant.step_dq_voltage(fp::DqVoltageCommand{-30.0, 90.0, 0.0, 1.0});
    sink += plant.outputs().TL_Nm + plant.state().iq_A + plant.energy_balance_residual_J();
  }
  EXPECT_TRUE(sink == sink);  // keep the loop
  return g_allocations.load() - before;
}
}  // namespace

TEST(Allocation, StepSampleOutputsDoNotAllocate) {
  fp::PlantParams p;
  p.sensors.current_noise_A = 0.1;
  p.sensors.theta_bits = 12;
  p.inverter.t_dead_s = 0.5e-6;
  EXPECT_EQ(run_and_count(p), 0);
}

TEST(Allocation, AlgebraicOutletDoesNotAllocate) {
  fp::PlantParams p;
  p.hydraulics.V_outlet_m3 = 0.0;
  EXPECT_EQ(run_and_count(p), 0);
}
