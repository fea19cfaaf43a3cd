// Hostile inputs to the plant emulator: huge or non-finite angles and states,
// parameters out of their physical ranges, bad command lines of fuelpump-plant.
#include <gtest/gtest.h>
#include <unistd.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "fuelpump/plant/params.hpp"
#include "fuelpump/plant/plant.hpp"

namespace fp = fuelpump::plant;

namespace {

// The turn-by-turn wrap the plant used for every angle of a normal run.
void reference_wrap(double& theta, std::int64_t& revs) {
  while (theta < 0.0) {
    theta += fp::kTwoPi;
    --revs;
  }
  while (theta >= fp::kTwoPi) {
    theta -= fp::kTwoPi;
    ++revs;
  }
}

std::string tmp(const std::string& name) {
  const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
  return ::testing::TempDir() + "fuelpump_plant_bad_" + std::to_string(::getpid()) + "_" + info->name() + "_" + name;
}

std::string read_file(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

struct Cli {
  int exit_code;
  std::string err;
};

// A hang (the defect) shows as the timeout's status 124, not as a stuck test.
Cli run_plant(const std::string& args) {
  const std::string err_path = tmp("stderr.txt");
  const std::string cmd =
      std::string("timeout 60 \"") + FUELPUMP_PLANT_EXE + "\" " + args + " > /dev/null 2> \"" + err_path + "\"";
  const int status = std::system(cmd.c_str());
  return Cli{WIFEXITED(status) ? WEXITSTATUS(status) : -1, read_file(err_path)};
}

}  // namespace

TEST(PlantWrap, NormalAnglesWrapBitForBitAsTheTurnLoop) {
  fp::Plant plant;
  for (double theta = -8.0 * fp::kTwoPi + 1e-3; theta < 8.0 * fp::kTwoPi; theta += 0.0137) {
    fp::PlantState s = plant.state();
    s.theta_m_rad = theta;
    s.revolutions = 5;
    plant.reset(s);
    double want = theta;
    std::int64_t revs = 5;
    reference_wrap(want, revs);
    ASSERT_EQ(plant.state().theta_m_rad, want) << "theta " << theta;
    ASSERT_EQ(plant.state().revolutions, revs) << "theta " << theta;
  }
}

TEST(PlantWrap, HugeAngleWrapsInConstantTime) {
  fp::Plant plant;
  for (double theta : {1e12, -1e12, 123456.789, -98765.4321}) {
    fp::PlantState s = plant.state();
    s.theta_m_rad = theta;
    s.revolutions = 0;
    plant.reset(s);  // the loop took ~1e11 turns here
    const fp::PlantState& w = plant.state();
    EXPECT_GE(w.theta_m_rad, 0.0);
    EXPECT_LT(w.theta_m_rad, fp::kTwoPi);
    const double back = static_cast<double>(w.revolutions) * fp::kTwoPi + w.theta_m_rad;
    EXPECT_NEAR(back, theta, 1e-12 * std::fabs(theta)) << theta;
  }
}

TEST(PlantWrap, NonFiniteOrAbsurdAngleIsRejected) {
  fp::Plant plant;
  for (double theta : {std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                       std::numeric_limits<double>::quiet_NaN(), 1e300}) {
    fp::PlantState s = plant.state();
    s.theta_m_rad = theta;
    EXPECT_THROW(plant.reset(s), std::invalid_argument) << theta;
  }
  EXPECT_THROW(plant.reset_steady(std::numeric_limits<double>::infinity()), std::invalid_argument);
  EXPECT_THROW(plant.reset_steady(-1e-3), std::invalid_argument);
}

TEST(PlantState, DivergingStateThrowsAndKeepsTheLastGoodState) {
  fp::Plant plant;
  plant.reset_steady(30.0 * fp::kM3sPerLpm);
  const fp::PlantState before = plant.state();
  EXPECT_THROW(plant.step_dq_voltage(fp::DqVoltageCommand{1e308, 1e308, 0.0, 0.0}), fp::PlantStateError);
  EXPECT_EQ(plant.state().t_s, before.t_s);
  EXPECT_EQ(plant.state().omega_m_rad_s, before.omega_m_rad_s);
  EXPECT_TRUE(std::isfinite(plant.state().theta_m_rad));
  EXPECT_THROW(plant.step_dq_voltage(fp::DqVoltageCommand{std::nan(""), 0.0, 0.0, 0.0}), std::invalid_argument);
}

// fuzz_replay_csv's find: 2e27 V on q from standstill ran the angle past what the
// deterministic sin/cos can reduce (an undefined cast under UBSan); now the period's
// state check reports it and the state before it is kept.
TEST(PlantState, AbsurdVoltageFromStandstillThrowsAndKeepsTheState) {
  fp::Plant plant;
  plant.reset_standstill();
  const fp::PlantState before = plant.state();
  EXPECT_THROW(plant.step_dq_voltage(fp::DqVoltageCommand{1.0, 2.0555e27, 0.0, 0.0}), fp::PlantStateError);
  EXPECT_EQ(plant.state().t_s, before.t_s);
  EXPECT_EQ(plant.state().theta_m_rad, before.theta_m_rad);
}

TEST(PlantParamsRange, TinyOutletAreaIsRejectedByName) {
  std::istringstream in("hydraulics.Ao_m2 = 1e-45\n");
  try {
    fp::parse_plant_params(in, "tiny.params");
    FAIL() << "accepted Ao_m2 = 1e-45";
  } catch (const fp::ParamsError& e) {
    EXPECT_NE(std::string(e.what()).find("hydraulics.Ao_m2"), std::string::npos) << e.what();
  }
}

// Every key (as the loader lists them) has a bound both ways, and the error names it.
TEST(PlantParamsRange, EveryKeyHasABoundNamedInTheError) {
  std::istringstream all(fp::format_plant_params(fp::PlantParams{}));
  std::string line;
  int checked = 0;
  while (std::getline(all, line)) {
    const std::string key = line.substr(0, line.find(' '));
    if (key == "sensors.seed") continue;  // any 64-bit seed is fine
    bool integer = false;  // the loader says so for 2.5
    try {
      std::istringstream half(key + " = 2.5\n");
      fp::parse_plant_params(half, "half.params");
    } catch (const fp::ParamsError& e) {
      integer = std::string(e.what()).find("not an integer") != std::string::npos;
    }
    for (const char* v : integer ? std::vector<const char*>{"1000000000", "-1000000000"}
                                 : std::vector<const char*>{"1e300", "-1e300"}) {
      std::istringstream in(key + " = " + v + "\n");
      try {
        fp::parse_plant_params(in, "range.params");
        ADD_FAILURE() << "accepted " << key << " = " << v;
      } catch (const fp::ParamsError& e) {
        EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
      }
    }
    ++checked;
  }
  EXPECT_GT(checked, 30);
}

TEST(PlantBadInputCli, HugeVoltageRowGivesExit2AtItsLine) {
  const std::string in = tmp("in.csv");
  std::ofstream(in) << "t_s,ud_V,uq_V,ux_V,uy_V\n0,0,10,0,0\n5e-05,1e308,1e308,0,0\n0.0001,0,0,0,0\n";
  const Cli r = run_plant("--replay \"" + in + "\" --out \"" + tmp("out.csv") + "\" --start-flow-lpm 30");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(in + ":3:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("not finite"), std::string::npos) << r.err;
}

TEST(PlantBadInputCli, ReplayOptionsOutOfRangeGiveExit2NamingTheOption) {
  const std::string in = tmp("in.csv");
  std::ofstream(in) << "t_s,ud_V,uq_V,ux_V,uy_V\n0,0,10,0,0\n";
  for (const std::string bad : {"--start-flow-lpm 1e5", "--start-flow-lpm -1", "--start-flow-lpm nan",
                                "--start-flow-lpm 3x"}) {
    const Cli r = run_plant("--replay \"" + in + "\" --out \"" + tmp("out.csv") + "\" " + bad);
    EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.err;
    EXPECT_NE(r.err.find("--start-flow-lpm"), std::string::npos) << r.err;
  }
  const Cli u = run_plant("--replay \"" + in + "\" --out \"" + tmp("out.csv") + "\" --frobnicate 1");
  EXPECT_EQ(u.exit_code, 2);
  EXPECT_NE(u.err.find("--frobnicate"), std::string::npos) << u.err;
  EXPECT_EQ(run_plant("--help").exit_code, 0);
}

TEST(PlantBadInputCli, BusOptionsOutOfRangeGiveExit2NamingTheOption) {
  // A bus that would open: the run must stop at the command line, not after.
  const std::string bus = "--bus udp:127.0.0.1:15391:15392,15393 --case 3 ";
  for (const std::string opt : {"--duration-s 1e6", "--duration-s 0", "--answer-timeout-ms 1e300",
                                "--deadline-threshold-us 1e300", "--cpu 3.7", "--priority 100",
                                "--mode fast", "--answer-timeout-ms -5"}) {
    const Cli r = run_plant(bus + opt);
    EXPECT_EQ(r.exit_code, 2) << opt << ": " << r.err;
    EXPECT_NE(r.err.find(opt.substr(0, opt.find(' '))), std::string::npos) << r.err;
  }
  EXPECT_EQ(run_plant("--bus udp:127.0.0.1:15391:15392,15393").exit_code, 2);  // neither --case nor --scenario
  EXPECT_EQ(run_plant("--bus x --case 3 --scenario y.toml").exit_code, 2);
  EXPECT_EQ(run_plant("--bus x --help").exit_code, 0);
}
