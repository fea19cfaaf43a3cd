#pragma once
// UART0 of mps2-an386: the CMSDK APB UART at 0x40004000; RX by interrupt (IRQ 0)
// into a ring buffer, TX polled.
// QEMU 7.2's model (hw/char/cmsdk-apb-uart.c) holds one byte in each direction:
//   TX  a write to DATA goes to the chardev at once; STATE.TXFULL stays set only
//       while the chardev cannot take it, so a writer waits on TXFULL;
//   RX  STATE.RXFULL when a byte is there; reading DATA clears it, and only then
//       does QEMU take the next byte from the chardev (can_receive is false while
//       RXFULL is set): no byte is lost however slowly the guest reads, the host
//       side waits. STATE.RXOVERRUN would say one was overwritten (counted).
// Why an interrupt and WFI rather than polling STATE: every guest access to the
// UART takes QEMU's global lock, and a guest spinning on STATE starves the I/O
// thread that delivers the next byte (measured: about 70 us a byte polled).
// The baud divisor only matters to a real serial backend (a socket ignores it).
#include <cstddef>
#include <cstdint>

namespace fuelpump::targets::qemu_mps2 {

class Uart {
 public:
  static constexpr std::uintptr_t kUart0 = 0x40004000u;
  static constexpr std::uint32_t kUart0RxIrq = 0;  // QEMU hw/arm/mps2.c: RX irq 0, TX irq 1
  explicit Uart(std::uintptr_t base) : base_(base) {}

  // TX and RX on, the RX interrupt enabled in the UART and the NVIC.
  void start(std::uint32_t rx_irq);
  // The RX interrupt handler: every waiting byte into the ring.
  void on_rx_interrupt();
  // One byte from the ring, if any (main loop only).
  bool try_read(std::uint8_t& byte);
  bool rx_empty() const { return head_ == tail_; }
  // Waits for room, then sends.
  void write(const std::uint8_t* data, std::size_t n);
  std::uint32_t overruns() const { return overruns_; }  // UART overrun flags and ring overflows

 private:
  static constexpr std::uint32_t kRingBytes = 4096;  // power of two
  std::uintptr_t base_;
  volatile std::uint32_t head_ = 0;  // written by the interrupt
  volatile std::uint32_t tail_ = 0;  // written by the main loop
  volatile std::uint32_t overruns_ = 0;
  std::uint8_t ring_[kRingBytes] = {};
};

}  // namespace fuelpump::targets::qemu_mps2
