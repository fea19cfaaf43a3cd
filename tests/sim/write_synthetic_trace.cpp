// Writes synthetic simulator traces (two "controllers" on a Case-1-like step)
// with the CSV writer and the column names tools/plot_case.py expects, for the
// plot test. Usage: sim_write_synthetic_trace OUT_DIR
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "metrics.hpp"

namespace {

void write(const std::filesystem::path& file, const std::string& controller, double lag_s,
           double ripple_A, double boost_V) {
  using fuelpump::sim::CsvCell;
  std::ofstream out(file);
  std::vector<std::string> columns(fuelpump::sim::kPlotColumns.begin(),
                                   fuelpump::sim::kPlotColumns.end());
  columns.emplace_back("u_dq_cmd_V");
  columns.emplace_back("voltage_limited");
  fuelpump::sim::CsvWriter w(out, columns);

  const double pi = std::acos(-1.0);
  const double dt = 5e-5, t_step = 0.05, T = 0.01;
  const double from = 10.0, to = 35.0;   // L/min
  const double rpm_per_lpm = 107.0, u_limit = 270.0 / std::sqrt(3.0);
  double shaped = from, meter = from;
  for (int k = 0; k <= 8000; ++k) {
    const double t = k * dt;
    const double cmd = t < t_step ? from : to;
    shaped += dt / T * (cmd - shaped);
    meter += dt / lag_s * (shaped - meter);
    const double rpm = meter * rpm_per_lpm;
    const double mesh = std::sin(2.0 * pi * 14.0 * rpm / 60.0 * t);
    const double flow = meter * (1.0 + 0.03 * mesh);
    const double iq = 2.0 + 0.35 * meter + ripple_A * mesh + (t >= t_step && t < t_step + 0.02 ? 30.0 : 0.0);
    const double id = 0.2 * ripple_A * mesh;
    const double we = rpm * 2.0 * pi / 60.0 * 4.0;
    const double boost = t >= t_step && t < t_step + 0.02 ? boost_V : 0.0;  // a transient that saturates
    const double ud_cmd = 0.5 * id - we * 1.2e-3 * iq, uq_cmd = 0.5 * iq + we * 0.05 + boost;
    const double mag = std::hypot(ud_cmd, uq_cmd);
    const bool limited = mag > u_limit;
    const double scale = limited ? u_limit / mag : 1.0;
    w.row({t, controller, cmd, shaped, meter, flow, rpm, id, iq, ud_cmd * scale, uq_cmd * scale,
           u_limit, mag, limited});
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: sim_write_synthetic_trace OUT_DIR\n";
    return 2;
  }
  const std::filesystem::path dir(argv[1]);
  std::filesystem::create_directories(dir);
  write(dir / "synthetic_pasmc.csv", "pasmc", 0.001, 1.0, 80.0);
  write(dir / "synthetic_pi.csv", "pi", 0.02, 0.3, 0.0);
  std::cout << "wrote " << (dir / "synthetic_pasmc.csv").string() << " and "
            << (dir / "synthetic_pi.csv").string() << "\n";
  return 0;
}
