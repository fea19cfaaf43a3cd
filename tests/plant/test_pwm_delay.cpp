// PWM update delay (inverter.pwm_update_delay_periods): the command given after
// the sample of period k is applied over period k+1.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <vector>

#include "fuelpump/plant/plant.hpp"
#include "plant_test_helpers.hpp"

namespace fp = fuelpump::plant;
namespace ft = fuelpump::plant::test;

namespace {
constexpr double kFlow35_m3_s = 35.0 * fp::kM3sPerLpm;
constexpr std::size_t kStepAt = 5;      // the duty step is given with the command of step 5
constexpr std::size_t kSteps = 12;
constexpr double kStepUq_V = 40.0;  // a q-voltage step: about 1.7 A more iq per period (L = 1.2 mH)

fp::Plant plant_with_delay(int periods) {
  fp::PlantParams p;
  p.inverter.pwm_update_delay_periods = periods;
  fp::Plant plant(p);
  plant.reset_steady(kFlow35_m3_s);
  return plant;
}

// Steady d-q voltage at the start state, then the q step from kStepAt on: duties
// from the rotor angle at the start (fixed stationary-frame vectors, so every
// plant gets the very same command sequence, whatever its own state).
std::vector<fp::InverterCommand> duty_step_programme() {
  const fp::Plant ref = plant_with_delay(0);
  const fp::PlantParams& p = ref.params();
  const double we = p.motor.pole_pairs * ref.state().omega_m_rad_s;
  const double ud = -we * p.motor.L_H * ref.state().iq_A;
  const double uq = p.motor.R_ohm * ref.state().iq_A + we * p.motor.psi_Wb;
  std::vector<fp::InverterCommand> cmds;
  for (std::size_t n = 0; n < kSteps; ++n) {
    fp::InverterCommand c;
    c.enable = true;
    c.duty = ft::duties_for_dqxy(ud, uq + (n >= kStepAt ? kStepUq_V : 0.0), 0.0, 0.0, 0.0, p.inverter.vdc_V);
    cmds.push_back(c);
  }
  return cmds;
}

std::vector<double> iq_after_each_step(fp::Plant plant, const std::vector<fp::InverterCommand>& cmds) {
  std::vector<double> iq;
  for (const fp::InverterCommand& c : cmds) {
    plant.step(c);
    iq.push_back(plant.state().iq_A);
  }
  return iq;
}
}  // namespace

TEST(PwmUpdateDelay, IsOnePeriodByDefault) {
  EXPECT_EQ(fp::PlantParams{}.inverter.pwm_update_delay_periods, 1);
}

TEST(PwmUpdateDelay, DutyStepShowsInTheCurrentsOnePeriodLater) {
  const std::vector<fp::InverterCommand> cmds = duty_step_programme();
  std::vector<fp::InverterCommand> no_step(cmds.size(), cmds.front());
  const std::vector<double> flat = iq_after_each_step(plant_with_delay(1), no_step);
  const std::vector<double> delayed = iq_after_each_step(plant_with_delay(1), cmds);
  const std::vector<double> prompt = iq_after_each_step(plant_with_delay(0), cmds);
  // Without the delay the period of step kStepAt already carries the step ...
  for (std::size_t n = 0; n < kStepAt; ++n) EXPECT_EQ(prompt[n], flat[n]) << n;
  EXPECT_GT(prompt[kStepAt] - flat[kStepAt], 1.0);
  // ... with it, that period still applies the old duties; the next one the new.
  for (std::size_t n = 0; n <= kStepAt; ++n) EXPECT_EQ(delayed[n], flat[n]) << n;
  EXPECT_GT(delayed[kStepAt + 1] - flat[kStepAt + 1], 1.0);
}

TEST(PwmUpdateDelay, DelayedPlantIsThePromptPlantFedTheCommandsOneStepLate) {
  // With the first command standing in for the one before it (see plant.hpp).
  const std::vector<fp::InverterCommand> cmds = duty_step_programme();
  std::vector<fp::InverterCommand> late{cmds.front()};
  late.insert(late.end(), cmds.begin(), cmds.end() - 1);
  EXPECT_EQ(iq_after_each_step(plant_with_delay(1), cmds), iq_after_each_step(plant_with_delay(0), late));
}

TEST(PwmUpdateDelay, AppliesToVoltageModeAndRestartsOnReset) {
  fp::Plant delayed = plant_with_delay(1);
  fp::Plant prompt = plant_with_delay(0);
  const fp::DqVoltageCommand a{-20.0, 120.0, 0.0, 0.0};
  const fp::DqVoltageCommand b{-20.0, 160.0, 0.0, 0.0};
  delayed.step_dq_voltage(a);  // first after the reset: its own command
  prompt.step_dq_voltage(a);
  EXPECT_EQ(delayed.state().iq_A, prompt.state().iq_A);
  delayed.step_dq_voltage(b);  // applies a
  EXPECT_EQ(delayed.outputs().uq_V, a.uq_V);
  delayed.step_dq_voltage(a);  // applies b
  EXPECT_EQ(delayed.outputs().uq_V, b.uq_V);
  // A reset empties the queue: b, given last, is never applied.
  delayed.reset_steady(kFlow35_m3_s);
  delayed.step_dq_voltage(a);
  EXPECT_EQ(delayed.outputs().uq_V, a.uq_V);
}

TEST(PwmUpdateDelay, KeyLoadsAndOutOfRangeIsRejectedByName) {
  std::istringstream off("inverter.pwm_update_delay_periods = 0\n");
  EXPECT_EQ(fp::parse_plant_params(off, "delay.params").inverter.pwm_update_delay_periods, 0);
  for (const char* v : {"2", "-1"}) {
    std::istringstream in(std::string("inverter.pwm_update_delay_periods = ") + v + "\n");
    try {
      fp::parse_plant_params(in, "delay.params");
      ADD_FAILURE() << "accepted " << v;
    } catch (const fp::ParamsError& e) {
      EXPECT_NE(std::string(e.what()).find("inverter.pwm_update_delay_periods"), std::string::npos) << e.what();
    }
  }
  std::istringstream frac("inverter.pwm_update_delay_periods = 0.5\n");
  EXPECT_THROW(fp::parse_plant_params(frac, "delay.params"), fp::ParamsError);
  fp::PlantParams p;
  p.inverter.pwm_update_delay_periods = 3;
  EXPECT_THROW(fp::Plant{p}, std::invalid_argument);
}
