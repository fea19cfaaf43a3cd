// fuelpump-protocol-doc: writes hal/protocol/README.md from fuelpump.dbc and
// README.md.in.
//   fuelpump-protocol-doc DBC TEMPLATE [OUTPUT]     (no OUTPUT: stdout)
// The build target fuelpump_protocol_readme runs it on the source tree; the test
// hal.ProtocolReadme.MatchesDbc fails when the committed page is out of date.
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include "dbc.hpp"
#include "readme.hpp"

int main(int argc, char** argv) {
  if (argc < 3 || argc > 4) {
    std::fprintf(stderr, "usage: fuelpump-protocol-doc DBC TEMPLATE [OUTPUT]\n");
    return 2;
  }
  fuelpump::protocol::dbc::File file;
  std::string error;
  if (!fuelpump::protocol::dbc::load(argv[1], &file, &error)) {
    std::fprintf(stderr, "fuelpump-protocol-doc: %s\n", error.c_str());
    return 1;
  }
  std::ifstream in(argv[2], std::ios::binary);
  if (!in) {
    std::fprintf(stderr, "fuelpump-protocol-doc: cannot open %s\n", argv[2]);
    return 1;
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  const std::string page = fuelpump::protocol::render_readme(file, ss.str());
  if (argc == 3) {
    std::cout << page;
    return std::cout.good() ? 0 : 1;
  }
  std::ofstream out(argv[3], std::ios::binary | std::ios::trunc);
  out << page;
  if (!out) {
    std::fprintf(stderr, "fuelpump-protocol-doc: cannot write %s\n", argv[3]);
    return 1;
  }
  return 0;
}
