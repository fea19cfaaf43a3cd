#pragma once
// One argument parser for every host program: CLI11 (Debian libcli11-dev), with
// typed options and ranges. A bad command line is one clear line on stderr that
// names the option, and exit status 2; --help prints the usage and exits 0.
//
//   CLI::App app{"what the program does", "fuelpump-x"};
//   double d = 1.0;
//   app.add_option("--duration-s", d, "run length")->check(fuelpump::cli::finite_range(0.0, 3600.0));
//   if (const int rc = fuelpump::cli::parse(app, argc, argv); rc >= 0) return rc;
//
// Integers: CLI11 rejects "3.7", "abc", "1abc", and a negative value for an
// unsigned option; add CLI::Range for the bounds. Floating point: use
// finite_range(), not CLI::Range, which lets NaN through. Input files:
// input_file(max_bytes), a regular file no larger than stated.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <system_error>

#include <CLI/CLI.hpp>

namespace fuelpump::cli {

// Parses argv. Returns -1 to go on, else the exit status: 0 after --help, 2 on an error.
inline int parse(CLI::App& app, int argc, const char* const* argv) {
  try {
    app.parse(argc, argv);
    return -1;
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) {  // --help and friends
      app.exit(e);
      return 0;
    }
    std::fprintf(stderr, "%s: %s\n(run '%s --help' for the usage)\n", app.get_name().c_str(), e.what(),
                 app.get_name().c_str());
    return 2;
  }
}

// A finite number in [lo, hi] (NaN, inf and trailing garbage are errors).
inline CLI::Validator finite_range(double lo, double hi) {
  const std::string desc = "FLOAT in [" + CLI::detail::to_string(lo) + ", " + CLI::detail::to_string(hi) + "]";
  return CLI::Validator(
      [lo, hi](std::string& text) -> std::string {
        double v = 0.0;
        if (!CLI::detail::lexical_cast(text, v)) return "'" + text + "' is not a number";
        if (!std::isfinite(v) || v < lo || v > hi) {
          return "'" + text + "' is outside [" + CLI::detail::to_string(lo) + ", " + CLI::detail::to_string(hi) + "]";
        }
        return std::string();
      },
      desc, "FINITE_RANGE");
}

// An input file: an existing regular file of at most max_bytes. A device
// (/dev/zero), a FIFO or a directory would make a line reader hang or fail late;
// the limit says up front how much a program reads into memory.
inline CLI::Validator input_file(std::uintmax_t max_bytes) {
  return CLI::Validator(
      [max_bytes](std::string& path) -> std::string {
        std::error_code ec;
        const std::filesystem::file_status st = std::filesystem::status(path, ec);
        if (ec || !std::filesystem::exists(st)) return "'" + path + "': no such file";
        if (!std::filesystem::is_regular_file(st)) return "'" + path + "' is not a regular file";
        const std::uintmax_t size = std::filesystem::file_size(path, ec);
        if (ec) return "'" + path + "': cannot read its size";
        if (size > max_bytes) {
          return "'" + path + "' is larger than the limit of " + std::to_string(max_bytes) + " bytes";
        }
        return std::string();
      },
      "FILE", "INPUT_FILE");
}

}  // namespace fuelpump::cli
