#pragma once
// Applies a pin table of stm32g4_gpio_config.hpp (masked read-modify-write per port;
// the port clocks must be on).
#include <cstdint>

#include "stm32g4_gpio_config.hpp"

namespace fuelpump::targets::stm32g4 {

void gpio_enable_port_clocks();
void gpio_configure(const Pin* pins, std::uint32_t count);

template <std::uint32_t N>
void gpio_configure(const Pin (&pins)[N]) {
  gpio_configure(pins, N);
}

}  // namespace fuelpump::targets::stm32g4
