#pragma once
// Command line and config-file parsing of fuelpump-design (kept in the library so
// it is unit tested).
#include "fuelpump/design/preview_design.hpp"

#include <istream>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace fuelpump::design {

// Bad argument or bad config file line; the tool prints what() and exits with 2.
class CliError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct CliOptions {
  DesignSpec spec;
  std::optional<std::string> header_path;
  bool json = false;
  bool bandwidth_check = false;
  bool help = false;
  // "fuelpump-design" followed by the arguments as given: recorded in the header.
  std::string command_line;
};

// args excludes argv[0]. Options are applied left to right (a later one wins, also
// over values read by an earlier --config).
CliOptions parse_cli(const std::vector<std::string>& args);

// key = value lines, '#' starts a comment, blank lines ignored. Keys: slow_hz,
// preview_ms, qe, qz, r (same value syntax as the options). Errors name source:line.
void apply_config(std::istream& in, const std::string& source_name, DesignSpec& spec);
void apply_config_file(const std::string& path, DesignSpec& spec);

std::string usage_text();

}  // namespace fuelpump::design
