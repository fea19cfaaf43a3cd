#include "stm32g4_gpio.hpp"

#include "stm32g4_mmio.hpp"

namespace fuelpump::targets::stm32g4 {

void gpio_enable_port_clocks() {
  std::uint32_t bits = 0u;
  for (std::uint32_t port = 0; port < kPortCount; ++port) bits |= rcc::kAhb2EnrGpioEn(port);
  modify(rcc::kAhb2Enr, 0u, bits);
  read_and_discard(rcc::kAhb2Enr);
}

void gpio_configure(const Pin* pins, std::uint32_t count) {
  for (std::uint32_t port = 0; port < kPortCount; ++port) {
    const PortSetup s = port_setup(pins, count, static_cast<Port>(port));
    if (s.moder_mask == 0u) continue;
    const std::uintptr_t b = gpio::port_base(port);
    // Alternate function, type, speed and pull first, the mode last: a pin switches to
    // its function with everything else already in place.
    modify(b + gpio::kAfrl, s.afrl_mask, s.afrl);
    modify(b + gpio::kAfrh, s.afrh_mask, s.afrh);
    modify(b + gpio::kOtyper, s.otyper_mask, s.otyper);
    modify(b + gpio::kOspeedr, s.ospeedr_mask, s.ospeedr);
    modify(b + gpio::kPupdr, s.pupdr_mask, s.pupdr);
    modify(b + gpio::kModer, s.moder_mask, s.moder);
  }
}

}  // namespace fuelpump::targets::stm32g4
