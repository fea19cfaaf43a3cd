// Test helpers of tests/design: a whole file as bytes, and the first line where two
// texts differ (for the checked-in generated headers against the tool's output).
#pragma once

#include <fstream>
#include <sstream>
#include <string>

namespace fuelpump::design::test {

inline std::string read_file(const char* path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline std::string first_difference(const std::string& a, const std::string& b) {
  std::istringstream sa(a), sb(b);
  std::string la, lb;
  int line = 0;
  while (true) {
    ++line;
    const bool ha = static_cast<bool>(std::getline(sa, la));
    const bool hb = static_cast<bool>(std::getline(sb, lb));
    if (!ha && !hb) return "identical lines; trailing bytes differ";
    if (la != lb || ha != hb) {
      return "line " + std::to_string(line) + ":\n  checked in: " + (ha ? la : "<eof>") +
             "\n  expected:   " + (hb ? lb : "<eof>");
    }
  }
}

}  // namespace fuelpump::design::test
