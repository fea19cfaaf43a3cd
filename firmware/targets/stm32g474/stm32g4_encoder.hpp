#pragma once
// Rotor position from an ABZ incremental encoder on TIM4 (register values from
// stm32g4_encoder_config.hpp). The angle is absolute only once the index has been seen:
// until then the board reports a sensor fault (board::kEncoderIndexRequired).
#include <cstdint>

#include "stm32g4_board_config.hpp"
#include "stm32g4_driver_status.hpp"
#include "stm32g4_encoder_config.hpp"

namespace fuelpump::targets::stm32g4 {

inline constexpr EncoderRegisters kEncoderConfig = make_encoder_config(board::kEncoderLines, board::kEncoderFilterCode);
inline constexpr std::uint32_t kEncoderCountsPerTurn = 4u * board::kEncoderLines;
static_assert(kEncoderConfig.arr == kEncoderCountsPerTurn - 1u && kEncoderConfig.arr <= 0xFFFFu, "TIM4 is 16 bit");

DriverStatus encoder_init();

// At run time the fast loop reads CNT and the index flag (AppBoard::adc_isr).

}  // namespace fuelpump::targets::stm32g4
