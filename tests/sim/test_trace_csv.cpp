// The trace CSV row (tools/sim write_trace_row, written into one buffer per row): each
// column of the header holds format_number of its field in the column's unit.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "closed_loop.hpp"

namespace fs = fuelpump::sim;

namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) out.push_back(cell);
  return out;
}

}  // namespace

TEST(TraceCsv, EachColumnIsItsFieldInItsUnit) {
  constexpr double kPi = 3.14159265358979323846;
  const double rpm = 60.0 / (2.0 * kPi);
  fs::TraceRow w{};
  w.t_s = 0.12345678901;
  w.flow_cmd_m3_s = 1.1e-3;
  w.flow_shaped_m3_s = 1.2e-3;
  w.flowmeter_m3_s = 1.3e-3;
  w.flow_m3_s = 1.4e-3;
  w.omega_rad_s = 1501.25;
  w.omega_est_rad_s = 1502.5;
  w.omega_ref_rad_s = -1503.75;
  w.id_A = -0.5;
  w.iq_A = 41.000000001;
  w.ix_A = 1e-20;
  w.iy_A = std::numeric_limits<double>::quiet_NaN();
  w.id_ref_A = 0.25;
  w.ud_V = -12.5;
  w.uq_V = 133.3333333333;
  w.u_dq_cmd_V = 150.0;
  w.u_limit_V = 155.5;
  w.voltage_limited = true;
  w.Po_Pa = 5.5e6;
  w.TL_Nm = 2.75;
  w.Te_Nm = -std::numeric_limits<double>::infinity();
  for (int i = 0; i < 6; ++i) w.duty[i] = 0.1 * (i + 1) + 1e-12;
  w.ym_omega_rad_s = 1499.0;
  w.s2 = 123456789012.0;
  w.eps2 = -3e-7;
  w.gam2 = 1.0 / 3.0;

  const std::map<std::string, std::string> want = {
      {"t_s", fs::format_number(w.t_s)},
      {"controller", "pasmc"},
      {"flow_cmd_lpm", fs::format_number(fs::m3_s_to_lpm(w.flow_cmd_m3_s))},
      {"flow_shaped_lpm", fs::format_number(fs::m3_s_to_lpm(w.flow_shaped_m3_s))},
      {"flowmeter_lpm", fs::format_number(fs::m3_s_to_lpm(w.flowmeter_m3_s))},
      {"flow_lpm", fs::format_number(fs::m3_s_to_lpm(w.flow_m3_s))},
      {"omega_rpm", fs::format_number(w.omega_rad_s * rpm)},
      {"omega_est_rpm", fs::format_number(w.omega_est_rad_s * rpm)},
      {"omega_ref_rpm", fs::format_number(w.omega_ref_rad_s * rpm)},
      {"id_A", "-0.5"},
      {"iq_A", fs::format_number(w.iq_A)},
      {"ix_A", "1e-20"},
      {"iy_A", "nan"},
      {"id_ref_A", "0.25"},
      {"ud_V", "-12.5"},
      {"uq_V", fs::format_number(w.uq_V)},
      {"u_dq_cmd_V", "150"},
      {"u_limit_V", "155.5"},
      {"voltage_limited", "1"},
      {"Po_MPa", fs::format_number(w.Po_Pa * 1e-6)},
      {"TL_Nm", "2.75"},
      {"Te_Nm", "-inf"},
      {"d_a1", fs::format_number(w.duty[0])},
      {"d_b1", fs::format_number(w.duty[1])},
      {"d_c1", fs::format_number(w.duty[2])},
      {"d_a2", fs::format_number(w.duty[3])},
      {"d_b2", fs::format_number(w.duty[4])},
      {"d_c2", fs::format_number(w.duty[5])},
      {"ym_omega_rpm", fs::format_number(w.ym_omega_rad_s * rpm)},
      {"s2", "1.23456789e+11"},
      {"eps2", "-3e-07"},
      {"gam2", "0.333333333"},
  };

  std::ostringstream os;
  fs::write_trace_header(os);
  fs::write_trace_row(os, w, "pasmc");
  w.voltage_limited = false;
  fs::write_trace_row(os, w, "pi");
  std::istringstream in(os.str());
  std::string header, row1, row2, rest;
  ASSERT_TRUE(std::getline(in, header) && std::getline(in, row1) && std::getline(in, row2));
  EXPECT_FALSE(std::getline(in, rest));
  const std::vector<std::string> names = split(header), cells = split(row1), cells2 = split(row2);
  ASSERT_EQ(names.size(), want.size());
  ASSERT_EQ(cells.size(), names.size());
  ASSERT_EQ(cells2.size(), names.size());
  for (std::size_t i = 0; i < names.size(); ++i) {
    const auto it = want.find(names[i]);
    ASSERT_NE(it, want.end()) << names[i];
    EXPECT_EQ(cells[i], it->second) << names[i];
    if (names[i] == "voltage_limited") {
      EXPECT_EQ(cells2[i], "0");
    } else if (names[i] == "controller") {
      EXPECT_EQ(cells2[i], "pi");
    } else {
      EXPECT_EQ(cells2[i], it->second) << names[i];
    }
  }
}
