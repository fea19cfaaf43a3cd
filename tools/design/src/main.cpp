// fuelpump-design: gain-design tool of the preview LQ servo (see README.md).
#include "fuelpump/cli/cli.hpp"
#include "fuelpump/design/cli.hpp"
#include "fuelpump/design/fixed_gains.hpp"
#include "fuelpump/design/preview_design.hpp"
#include "fuelpump/design/report.hpp"

#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

namespace {

constexpr int kExitDesignFailure = 1;
constexpr int kExitBadArguments = 2;  // also fuelpump::cli::parse's status for a bad command line

}  // namespace

int main(int argc, char** argv) {
  using namespace fuelpump::design;
  CliOptions opt;
  opt.command_line = recorded_command_line(std::vector<std::string>(argv + 1, argv + argc));
  CLI::App app{"", "fuelpump-design"};
  add_cli_options(app, opt);
  if (const int rc = fuelpump::cli::parse(app, argc, argv); rc >= 0) return rc;

  DesignResult result;
  try {
    result = design_preview_servo(opt.spec);
  } catch (const DesignError& e) {
    std::cerr << "fuelpump-design: " << e.what() << "\n";
    const bool user_input = e.kind() == DesignError::Kind::InvalidInput ||
                            e.kind() == DesignError::Kind::NotDetectable;
    return user_input ? kExitBadArguments : kExitDesignFailure;
  }

  // The fixed-point build's gains: quantised in the fixed drive's formats, the closed
  // loop recomputed with them.
  FixedGainsResult fixed;
  if (opt.fixed || opt.fixed_header_path) fixed = quantise_for_fixed(result, opt.spec, fixed_drive_gain_formats());
  if (opt.json) {
    std::string text = json_text(result, opt.spec);
    if (opt.fixed) {  // one more member of the top-level object
      const std::size_t end = text.rfind('}');
      text = text.substr(0, end);
      while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
      text += ",\n  \"fixed\": " + fixed_gains_json(result, fixed) + "\n}\n";
    }
    std::cout << text;
  } else {
    std::cout << summary_text(result, opt.spec);
    if (opt.bandwidth_check) std::cout << bandwidth_text(result, opt.spec);
    if (opt.fixed) std::cout << fixed_gains_text(result, fixed, opt.spec);
  }
  if (opt.json && opt.bandwidth_check) std::cerr << bandwidth_text(result, opt.spec);

  const bool residual_ok = result.riccati_residual <= kRiccatiResidualLimit;
  if (!residual_ok) {
    std::cerr << "fuelpump-design: warning: relative Riccati residual " << result.riccati_residual
              << " exceeds " << kRiccatiResidualLimit
              << " (ill-conditioned weights?); gains not trustworthy\n";
  }
  if (opt.header_path) {
    if (!residual_ok) {
      std::cerr << "fuelpump-design: not writing '" << *opt.header_path
                << "': Riccati residual above the acceptance limit\n";
      return kExitDesignFailure;
    }
    const std::string text = header_text(result, opt.spec, opt.command_line);
    std::ofstream out(*opt.header_path, std::ios::binary | std::ios::trunc);
    out << text;
    out.close();
    if (!out) {
      std::cerr << "fuelpump-design: cannot write '" << *opt.header_path << "'\n";
      return kExitDesignFailure;
    }
    (opt.json ? std::cerr : std::cout) << "wrote " << *opt.header_path << "\n";
  }
  if (opt.fixed_header_path) {
    if (!residual_ok || fixed.saturated_gains != 0 || fixed.spectral_radius >= 1.0) {
      std::cerr << "fuelpump-design: not writing '" << *opt.fixed_header_path << "': "
                << (!residual_ok ? "Riccati residual above the acceptance limit"
                                 : fixed.saturated_gains != 0 ? "a gain does not fit its fixed-point format"
                                                              : "the quantised closed loop is not stable")
                << "\n";
      return kExitDesignFailure;
    }
    std::ofstream out(*opt.fixed_header_path, std::ios::binary | std::ios::trunc);
    out << fixed_header_text(result, fixed, opt.spec, opt.command_line);
    out.close();
    if (!out) {
      std::cerr << "fuelpump-design: cannot write '" << *opt.fixed_header_path << "'\n";
      return kExitDesignFailure;
    }
    (opt.json ? std::cerr : std::cout) << "wrote " << *opt.fixed_header_path << "\n";
  }
  return 0;
}
