#pragma once
// Renders hal/protocol/README.md from the DBC and the template README.md.in:
//   @NODES@            table of the DBC nodes
//   @MESSAGE_TABLE@    one row per message
//   @MESSAGE_DETAILS@  one section per message: signals, values, reserved bits
#include <string>

#include "dbc.hpp"

namespace fuelpump::protocol {

std::string render_readme(const dbc::File& file, const std::string& template_text);

}  // namespace fuelpump::protocol
