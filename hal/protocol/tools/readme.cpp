#include "readme.hpp"

#include <cctype>
#include <cstdio>
#include <vector>

namespace fuelpump::protocol {
namespace {

std::string hex_id(std::uint32_t id) {
  char b[16];
  std::snprintf(b, sizeof b, "0x%03X", static_cast<unsigned>(id));
  return b;
}

std::string period(long long us) {
  if (us <= 0) return "-";
  if (us < 100) return std::to_string(us) + " µs";
  char b[32];
  std::snprintf(b, sizeof b, "%.3f", static_cast<double>(us) / 1000.0);
  std::string s = b;
  while (!s.empty() && s.back() == '0') s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s + " ms";
}

std::string bit_pos(unsigned bit) { return std::to_string(bit / 8U) + "." + std::to_string(bit % 8U); }

// Byte range of bits [first, last]: "0-3" when whole bytes, else byte.bit ends.
std::string byte_span(unsigned first, unsigned last) {
  if (first % 8U == 0U && last % 8U == 7U) {
    const unsigned b0 = first / 8U, b1 = last / 8U;
    return b0 == b1 ? std::to_string(b0) : std::to_string(b0) + "-" + std::to_string(b1);
  }
  return first == last ? bit_pos(first) : bit_pos(first) + "-" + bit_pos(last);
}

std::string type_of(const dbc::Signal& s) {
  if (s.value_type == 1) return "float32";
  if (s.value_type == 2) return "float64";
  return (s.is_signed ? "s" : "u") + std::to_string(s.length);
}

std::string anchor(const dbc::Message& m) {
  std::string a = hex_id(m.id).substr(2) + "-" + m.name;
  for (char& c : a) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return a;
}

std::string cell(const std::string& s) { return s.empty() ? "" : s; }

std::string frame_kind(const dbc::Message& m) {
  return m.attribute_int("VFrameFormat", 0) == 14 ? "CAN FD" : "CAN 2.0";
}

std::string receivers(const dbc::Message& m) {
  std::vector<std::string> r;
  for (const dbc::Signal& s : m.signals) {
    for (const std::string& n : s.receivers) {
      bool seen = false;
      for (const std::string& x : r) seen = seen || x == n;
      if (!seen) r.push_back(n);
    }
  }
  std::string out;
  for (std::size_t i = 0; i < r.size(); ++i) out += (i == 0 ? "" : ", ") + r[i];
  return out;
}

std::string nodes_table(const dbc::File& f) {
  std::string s = "| Node | Role |\n|---|---|\n";
  for (const dbc::Node& n : f.nodes) s += "| " + n.name + " | " + n.comment + " |\n";
  return s;
}

std::string message_table(const dbc::File& f) {
  std::string s =
      "| ID | Message | Frame | Bytes | From | To | Period | E2E Data ID | Timeout |\n"
      "|---|---|---|---|---|---|---|---|---|\n";
  for (const dbc::Message& m : f.messages) {
    const long long data_id = m.attribute_int("FpE2eDataId", 0);
    const long long timeout = m.attribute_int("FpTimeoutMs", 0);
    char did[16];
    std::snprintf(did, sizeof did, "0x%04llX", data_id);
    s += "| " + hex_id(m.id) + " | [" + m.name + "](#" + anchor(m) + ") | " +
         frame_kind(m) + " | " + std::to_string(m.length) + " | " + m.sender + " | " + receivers(m) + " | " +
         period(m.attribute_int("FpCycleTimeUs", 0)) + " | " + (data_id != 0 ? std::string(did) : "-") + " | " +
         (timeout != 0 ? std::to_string(timeout) + " ms" : "-") + " |\n";
  }
  return s;
}

std::string reserved_bits(const dbc::Message& m) {
  const unsigned bits = 8U * m.length;
  std::vector<bool> used(bits, false);
  for (const dbc::Signal& s : m.signals) {
    for (unsigned b = s.start_bit; b < s.start_bit + s.length && b < bits; ++b) used[b] = true;
  }
  std::string out;
  unsigned b = 0;
  while (b < bits) {
    if (used[b]) {
      ++b;
      continue;
    }
    const unsigned first = b;
    while (b < bits && !used[b]) ++b;
    const unsigned last = b - 1U;
    if (!out.empty()) out += ", ";
    const bool one_byte = first / 8U == last / 8U;
    out += "bits " + std::to_string(first) + (first == last ? "" : "-" + std::to_string(last)) +
           (one_byte ? " (byte " : " (bytes ") + byte_span(first, last) + ")";
  }
  return out;
}

std::string message_details(const dbc::File& f) {
  std::string s;
  for (const dbc::Message& m : f.messages) {
    s += "### " + hex_id(m.id).substr(2) + " " + m.name + "\n\n";
    if (!m.comment.empty()) s += m.comment + "\n\n";
    s += "ID " + hex_id(m.id) + ", " + frame_kind(m) + ", " + std::to_string(m.length) + " bytes, " + m.sender +
         " → " + receivers(m) + ", every " + period(m.attribute_int("FpCycleTimeUs", 0)) + ".";
    const long long data_id = m.attribute_int("FpE2eDataId", 0);
    if (data_id != 0) {
      char did[16];
      std::snprintf(did, sizeof did, "0x%04llX", data_id);
      s += " E2E: Data ID " + std::string(did) + ", max counter delta " +
           std::to_string(m.attribute_int("FpE2eMaxDeltaCounter", 0)) + ", timeout " +
           std::to_string(m.attribute_int("FpTimeoutMs", 0)) + " ms.";
    }
    s += "\n\n";
    s += "| Signal | Start bit | Bits | Bytes | Type | Factor | Offset | Min | Max | Unit | Description |\n";
    s += "|---|---|---|---|---|---|---|---|---|---|---|\n";
    std::string values;
    for (const dbc::Signal& g : m.signals) {
      s += "| " + g.name + " | " + std::to_string(g.start_bit) + " | " + std::to_string(g.length) + " | " +
           byte_span(g.start_bit, g.start_bit + g.length - 1U) + " | " + type_of(g) + " | " + g.factor_text + " | " +
           g.offset_text + " | " + g.min_text + " | " + g.max_text + " | " + cell(g.unit) + " | " + g.comment +
           " |\n";
      if (!g.values.empty()) {
        values += "- " + g.name + ":";
        for (std::size_t i = 0; i < g.values.size(); ++i) {
          values += (i == 0 ? " " : ", ") + std::to_string(g.values[i].first) + " = " + g.values[i].second;
        }
        values += "\n";
      }
    }
    s += "\n";
    if (!values.empty()) s += "Values:\n\n" + values + "\n";
    const std::string reserved = reserved_bits(m);
    s += reserved.empty() ? std::string("Reserved bits: none (every bit belongs to a signal).\n\n")
                          : "Reserved bits, sent as 0 and checked to be 0: " + reserved + ".\n\n";
  }
  while (s.size() >= 2 && s[s.size() - 1] == '\n' && s[s.size() - 2] == '\n') s.pop_back();
  return s;
}

void replace_all(std::string& s, const std::string& key, const std::string& value) {
  for (std::size_t p = s.find(key); p != std::string::npos; p = s.find(key, p + value.size())) {
    s.replace(p, key.size(), value);
  }
}

}  // namespace

std::string render_readme(const dbc::File& file, const std::string& template_text) {
  std::string s = template_text;
  replace_all(s, "@NODES@", nodes_table(file));
  replace_all(s, "@MESSAGE_TABLE@", message_table(file));
  replace_all(s, "@MESSAGE_DETAILS@", message_details(file));
  return s;
}

}  // namespace fuelpump::protocol
