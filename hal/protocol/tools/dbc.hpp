#pragma once
// A small DBC reader (host only): the subset hal/protocol/fuelpump.dbc uses.
//   BU_  nodes              BO_  messages           SG_  signals (no multiplexing)
//   SIG_VALTYPE_ float32    CM_  BU_/BO_/SG_ comments
//   BA_  message attributes (and global ones)       VAL_ value descriptions
// Everything else (NS_, BS_, BA_DEF_, BA_DEF_DEF_, VERSION) is skipped. Used by the
// DBC-vs-table test (tests/hal/test_dbc_consistency.cpp) and the README generator.
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace fuelpump::protocol::dbc {

struct Signal {
  std::string name;
  unsigned start_bit = 0;
  unsigned length = 0;
  int byte_order = 1;  // 1 Intel (little-endian), 0 Motorola
  bool is_signed = false;
  double factor = 1.0, offset = 0.0, min = 0.0, max = 0.0;
  std::string factor_text, offset_text, min_text, max_text;  // as written in the file
  std::string unit;
  std::vector<std::string> receivers;
  int value_type = 0;  // SIG_VALTYPE_: 0 integer, 1 float32, 2 float64
  std::string comment;
  std::vector<std::pair<long long, std::string>> values;  // VAL_
};

struct Message {
  std::uint32_t id = 0;  // as in the file (bit 31 = extended)
  std::string name;
  unsigned length = 0;
  std::string sender;
  std::vector<Signal> signals;
  std::string comment;
  std::map<std::string, std::string> attributes;  // BA_ "name" BO_ id value (quotes removed)

  const Signal* signal(const std::string& n) const;
  // Attribute as an integer; fallback if absent.
  long long attribute_int(const std::string& n, long long fallback) const;
};

struct Node {
  std::string name;
  std::string comment;
};

struct File {
  std::string version;
  std::vector<Node> nodes;
  std::vector<Message> messages;
  std::map<std::string, std::string> attributes;  // global BA_

  const Message* message(std::uint32_t id) const;
  const Message* message(const std::string& name) const;
};

// false with "line N: what" in *error; every number is range-checked (ids 11-bit or
// 29-bit with bit 31 set, lengths up to 64 bytes, signals inside their message,
// VAL_ values in int64). load(): a regular file of at most 16 MiB.
bool parse(const std::string& text, File* out, std::string* error);
bool load(const std::string& path, File* out, std::string* error);

}  // namespace fuelpump::protocol::dbc
