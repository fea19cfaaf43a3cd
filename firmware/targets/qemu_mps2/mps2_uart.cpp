#include "mps2_uart.hpp"

#include "fuelpump/targets/cortex_m4.hpp"

namespace fuelpump::targets::qemu_mps2 {
namespace {

namespace cm4 = cortex_m4;

// Register offsets and bits, ARM CMSDK APB UART (DDI 0479, section 4.2).
constexpr std::uintptr_t kData = 0x00u;
constexpr std::uintptr_t kState = 0x04u;
constexpr std::uintptr_t kCtrl = 0x08u;
constexpr std::uintptr_t kIntStatus = 0x0Cu;  // write 1 to clear
constexpr std::uintptr_t kBaudDiv = 0x10u;
constexpr std::uint32_t kStateTxFull = 1u << 0;
constexpr std::uint32_t kStateRxFull = 1u << 1;
constexpr std::uint32_t kStateTxOverrun = 1u << 2;
constexpr std::uint32_t kStateRxOverrun = 1u << 3;
constexpr std::uint32_t kCtrlTxEnable = 1u << 0;
constexpr std::uint32_t kCtrlRxEnable = 1u << 1;
constexpr std::uint32_t kCtrlRxIntEnable = 1u << 3;
constexpr std::uint32_t kIntRx = 1u << 1;
constexpr std::uintptr_t kNvicIser0 = 0xE000E100u;
// 25 MHz / 16 (the smallest divisor the model accepts): about 1.5 Mbit/s on a real port.
constexpr std::uint32_t kBaudDivisor = 16u;

}  // namespace

void Uart::start(std::uint32_t rx_irq) {
  cm4::reg32(base_ + kCtrl) = 0u;
  cm4::reg32(base_ + kBaudDiv) = kBaudDivisor;
  cm4::reg32(base_ + kState) = kStateRxOverrun | kStateTxOverrun;  // write 1 to clear
  cm4::reg32(base_ + kIntStatus) = 0xFu;
  cm4::reg32(base_ + kCtrl) = kCtrlTxEnable | kCtrlRxEnable | kCtrlRxIntEnable;
  cm4::reg32(kNvicIser0 + 4u * (rx_irq / 32u)) = 1u << (rx_irq % 32u);
}

void Uart::on_rx_interrupt() {
  // Clear first, then drain: a byte that comes after the last look raises it again.
  cm4::reg32(base_ + kIntStatus) = kIntRx;
  for (;;) {
    const std::uint32_t state = cm4::reg32(base_ + kState);
    if ((state & kStateRxOverrun) != 0u) {
      overruns_ = overruns_ + 1u;
      cm4::reg32(base_ + kState) = kStateRxOverrun;
    }
    if ((state & kStateRxFull) == 0u) return;
    const std::uint8_t byte = static_cast<std::uint8_t>(cm4::reg32(base_ + kData) & 0xFFu);
    const std::uint32_t head = head_;
    if (head - tail_ == kRingBytes) {
      overruns_ = overruns_ + 1u;  // the main loop is that far behind: the byte is lost, and counted
      continue;
    }
    ring_[head % kRingBytes] = byte;
    __asm__ volatile("" : : : "memory");  // the byte before the index that publishes it
    head_ = head + 1u;
  }
}

bool Uart::try_read(std::uint8_t& byte) {
  const std::uint32_t tail = tail_;
  if (head_ == tail) return false;
  __asm__ volatile("" : : : "memory");
  byte = ring_[tail % kRingBytes];
  tail_ = tail + 1u;
  return true;
}

void Uart::write(const std::uint8_t* data, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    while ((cm4::reg32(base_ + kState) & kStateTxFull) != 0u) {
    }
    cm4::reg32(base_ + kData) = data[i];
  }
}

}  // namespace fuelpump::targets::qemu_mps2
