#pragma once
// Everything of the fuel-pump bus protocol (portable: no OS, no heap).
#include "fuelpump/hal/can_frame.hpp"
#include "fuelpump/protocol/codec.hpp"
#include "fuelpump/protocol/crc8.hpp"
#include "fuelpump/protocol/e2e.hpp"
#include "fuelpump/protocol/messages.hpp"
#include "fuelpump/protocol/sequence.hpp"
#include "fuelpump/protocol/signal_table.hpp"
#include "fuelpump/protocol/status.hpp"
