// fuelpump-plant --replay: CSV round trip and bad-input handling (exit 2, file:line).
#include <gtest/gtest.h>
#include <unistd.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "fuelpump/plant/plant.hpp"
#include "fuelpump/plant/replay.hpp"
#include "plant_test_helpers.hpp"

namespace fp = fuelpump::plant;
namespace ft = fuelpump::plant::test;

namespace {
constexpr int kRows = 200;
constexpr double kStartFlow_lpm = 35.0;
constexpr double kT0_s = 0.5;
const char* const kOutHeader = "t_s,id_A,iq_A,ix_A,iy_A,omega_rad_s,theta_m_rad,flow_m3_s,Po_Pa,TL_Nm,flowmeter_m3_s";

std::string tmp(const std::string& name) {
  const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
  return ::testing::TempDir() + "fuelpump_plant_" + std::to_string(::getpid()) + "_" + info->name() + "_" + name;
}

void write_file(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
}

std::string read_file(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

struct RunResult {
  int exit_code;
  std::string err;
};

RunResult run_cli(const std::string& args) {
  const std::string err_path = tmp("stderr.txt");
  const std::string cmd = std::string("\"") + FUELPUMP_PLANT_EXE + "\" " + args + " 2> \"" + err_path + "\"";
  const int status = std::system(cmd.c_str());
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return RunResult{code, read_file(err_path)};
}

std::vector<std::vector<double>> parse_csv(const std::string& text, std::string& header) {
  std::istringstream in(text);
  std::getline(in, header);
  std::vector<std::vector<double>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<double> r;
    std::istringstream ls(line);
    std::string cell;
    while (std::getline(ls, cell, ',')) r.push_back(std::strtod(cell.c_str(), nullptr));
    rows.push_back(r);
  }
  return rows;
}

std::vector<double> row_of(const fp::Plant& plant) {
  const fp::PlantState& s = plant.state();
  const fp::PlantOutputs o = plant.outputs();
  return {s.t_s, s.id_A, s.iq_A, s.ix_A, s.iy_A, s.omega_m_rad_s, s.theta_m_rad, o.Qout_m3_s, s.Po_Pa, o.TL_Nm,
          s.flowmeter_m3_s};
}

// Drives an in-process plant with a duty pattern, writes the inputs as CSV and
// returns the expected output rows.
std::vector<std::vector<double>> make_duty_case(const std::string& csv_path, const fp::PlantParams& params) {
  fp::Plant plant(params);
  plant.reset_steady(kStartFlow_lpm * fp::kM3sPerLpm);
  fp::PlantState s = plant.state();
  s.t_s = kT0_s;
  plant.reset(s);
  std::vector<std::vector<double>> expected{row_of(plant)};
  std::string csv = "t_s,d_a1,d_b1,d_c1,d_a2,d_b2,d_c2\n";
  char buf[512];
  const double p = plant.params().motor.pole_pairs;
  for (int n = 0; n < kRows; ++n) {
    const double t = kT0_s + n * plant.pwm_period_s();
    const fp::SensorSample smp = plant.sample();
    const double we = p * plant.state().omega_m_rad_s;
    const double uq = plant.params().motor.R_ohm * plant.state().iq_A + we * plant.params().motor.psi_Wb + 5.0;
    const double ud = -we * plant.params().motor.L_H * plant.state().iq_A;
    fp::InverterCommand cmd{ft::duties_for_dqxy(ud, uq, 1.0, 0.0, p * smp.theta_m_rad, smp.vdc_V), true};
    std::snprintf(buf, sizeof buf, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", t, cmd.duty[0], cmd.duty[1],
                  cmd.duty[2], cmd.duty[3], cmd.duty[4], cmd.duty[5]);
    csv += buf;
    // The CLI reads the duties back from text: use exactly what it will read.
    for (double& d : cmd.duty) {
      std::snprintf(buf, sizeof buf, "%.17g", d);
      d = std::strtod(buf, nullptr);
    }
    plant.step(cmd);
    expected.push_back(row_of(plant));
  }
  write_file(csv_path, csv);
  return expected;
}

std::string simple_duty_csv(int rows, double dt_s) {
  std::string csv = "t_s,d_a1,d_b1,d_c1,d_a2,d_b2,d_c2\n";
  char buf[256];
  for (int n = 0; n < rows; ++n) {
    std::snprintf(buf, sizeof buf, "%.9g,0.5,0.5,0.5,0.5,0.5,0.5\n", n * dt_s);
    csv += buf;
  }
  return csv;
}

constexpr double kPwmPeriod_s = 1.0 / fp::assumed::kPwmFrequency_Hz;
}  // namespace

TEST(ReplayCli, DutyCsvRoundTripMatchesInProcessPlantBitForBit) {
  const std::string in = tmp("in.csv"), out = tmp("out.csv");
  const auto expected = make_duty_case(in, fp::PlantParams{});
  const RunResult r = run_cli("--replay \"" + in + "\" --out \"" + out + "\" --start-flow-lpm 35");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::string header;
  const auto rows = parse_csv(read_file(out), header);
  EXPECT_EQ(header, kOutHeader);
  ASSERT_EQ(rows.size(), expected.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    ASSERT_EQ(rows[i].size(), expected[i].size()) << "row " << i;
    for (std::size_t c = 0; c < rows[i].size(); ++c) ASSERT_EQ(rows[i][c], expected[i][c]) << "row " << i << " col " << c;
  }
}

TEST(ReplayCli, ParamsFileIsApplied) {
  const std::string in = tmp("in.csv"), out = tmp("out.csv"), prm = tmp("plant.params");
  write_file(prm, "# Case 2.2 flux, algebraic outlet\nmotor.psi_Wb = 0.02\nhydraulics.V_outlet_m3 = 0\n");
  fp::PlantParams p;
  p.motor.psi_Wb = 0.02;
  p.hydraulics.V_outlet_m3 = 0.0;
  const auto expected = make_duty_case(in, p);
  const RunResult r =
      run_cli("--replay \"" + in + "\" --out \"" + out + "\" --params \"" + prm + "\" --start-flow-lpm 35");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::string header;
  const auto rows = parse_csv(read_file(out), header);
  ASSERT_EQ(rows.size(), expected.size());
  EXPECT_EQ(rows.back(), expected.back());
}

TEST(ReplayCli, VoltageCsvGivesOneRowPerStepPlusInitial) {
  const std::string in = tmp("in.csv"), out = tmp("out.csv");
  std::string csv = "t_s,ud_V,uq_V,ux_V,uy_V\n";
  char buf[128];
  for (int n = 0; n < 50; ++n) {
    std::snprintf(buf, sizeof buf, "%.17g,0,20,0,0\n", n * kPwmPeriod_s);
    csv += buf;
  }
  write_file(in, csv);
  const RunResult r = run_cli("--replay \"" + in + "\" --out \"" + out + "\"");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::string header;
  const auto rows = parse_csv(read_file(out), header);
  ASSERT_EQ(rows.size(), 51u);
  EXPECT_GT(rows.back()[2], 0.0);  // uq > 0 from standstill drives iq > 0
  EXPECT_NEAR(rows.back()[0], 50 * kPwmPeriod_s, 1e-15);
}

TEST(ReplayCli, NotANumberGivesExit2WithLine) {
  const std::string in = tmp("in.csv");
  std::string csv = simple_duty_csv(5, kPwmPeriod_s);
  const std::size_t pos = csv.find("0.5", csv.find('\n', csv.find('\n', csv.find('\n') + 1) + 1));  // line 4
  csv.replace(pos, 3, "abc");
  write_file(in, csv);
  const RunResult r = run_cli("--replay \"" + in + "\" --out \"" + tmp("out.csv") + "\"");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(in + ":4:"), std::string::npos) << r.err;
}

TEST(ReplayCli, WrongColumnCountGivesExit2WithLine) {
  const std::string in = tmp("in.csv");
  write_file(in, "t_s,d_a1,d_b1,d_c1,d_a2,d_b2,d_c2\n0,0.5,0.5,0.5,0.5,0.5,0.5\n5e-05,0.5,0.5,0.5,0.5,0.5\n");
  const RunResult r = run_cli("--replay \"" + in + "\" --out \"" + tmp("out.csv") + "\"");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(in + ":3:"), std::string::npos) << r.err;
}

TEST(ReplayCli, TimeNotAdvancingOnePeriodGivesExit2WithLine) {
  const std::string in = tmp("in.csv");
  std::string csv = simple_duty_csv(4, kPwmPeriod_s);
  csv += "0.00025,0.5,0.5,0.5,0.5,0.5,0.5\n";  // row index 4 should be 0.0002 (a row is missing)
  write_file(in, csv);
  const RunResult r = run_cli("--replay \"" + in + "\" --out \"" + tmp("out.csv") + "\"");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(in + ":6:"), std::string::npos) << r.err;
}

TEST(ReplayCli, TimeWithinToleranceIsAccepted) {
  const std::string in = tmp("in.csv");
  std::string csv = simple_duty_csv(4, kPwmPeriod_s);
  csv += "0.0002004,0.5,0.5,0.5,0.5,0.5,0.5\n";  // 0.4 us late: inside 1 % of 50 us
  write_file(in, csv);
  const RunResult r = run_cli("--replay \"" + in + "\" --out \"" + tmp("out.csv") + "\"");
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

TEST(ReplayCli, BadHeaderGivesExit2WithLine1) {
  const std::string in = tmp("in.csv");
  write_file(in, "time,d1,d2\n0,0.5,0.5\n");
  const RunResult r = run_cli("--replay \"" + in + "\" --out \"" + tmp("out.csv") + "\"");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(in + ":1:"), std::string::npos) << r.err;
}

TEST(ReplayCli, BadParamsFileGivesExit2WithLine) {
  const std::string in = tmp("in.csv"), prm = tmp("bad.params");
  write_file(in, simple_duty_csv(3, kPwmPeriod_s));
  write_file(prm, "motor.R_ohm = 0.5\nmotor.flux = 0.02\n");
  const RunResult r = run_cli("--replay \"" + in + "\" --out \"" + tmp("out.csv") + "\" --params \"" + prm + "\"");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(prm + ":2:"), std::string::npos) << r.err;
}

TEST(ReplayCli, MissingArgumentsGiveExit2) {
  EXPECT_EQ(run_cli("--replay").exit_code, 2);
  EXPECT_EQ(run_cli("").exit_code, 2);
}

// The output is removed when the input turns out bad: it must be a regular file
// (or a new one). A FIFO in its place is refused before anything is opened (an
// open would block; a device such as /dev/null would be deleted, as root).
TEST(ReplayCli, OutputThatIsNotARegularFileIsRefusedAndKept) {
  const std::string in = tmp("in_fifo.csv");
  write_file(in, "t_s,d_a1,d_b1,d_c1,d_a2,d_b2,d_c2\nabc\n");
  const std::string fifo = tmp("out.fifo");
  std::remove(fifo.c_str());
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const RunResult r = run_cli("--replay \"" + in + "\" --out \"" + fifo + "\"");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("not a regular file"), std::string::npos) << r.err;
  struct stat st {};
  EXPECT_EQ(::stat(fifo.c_str(), &st), 0) << "the FIFO was removed";
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
  std::remove(fifo.c_str());
}
