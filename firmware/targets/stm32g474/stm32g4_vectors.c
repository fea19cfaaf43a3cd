/* STM32G474 vector table: the 16 Cortex-M4 system vectors and the 102 interrupt lines
 * 0..101 of RM0440 rev 4, table 97 (position 85 is reserved on the G474). Handler
 * names follow ST's convention (<line>_IRQHandler); each is a weak alias of an
 * unused-vector handler, so a driver defines e.g. ADC1_2_IRQHandler to take its line.
 * Entries are placed by IRQ number ([16 + n]), so a missing line cannot shift the rest. */
#include <stdint.h>

#include "fuelpump/targets/cortex_m4_runtime.h"

extern uint32_t __stack_top;

/* Tail call, so Default_Handler still sees the exception's EXC_RETURN in lr. */
__attribute__((naked)) static void unused_vector(void) { __asm__ volatile("b Default_Handler"); }

#define FUELPUMP_G474_SYSTEM_VECTORS(X) \
  X(2, NMI_Handler)                     \
  X(3, HardFault_Handler)               \
  X(4, MemManage_Handler)               \
  X(5, BusFault_Handler)                \
  X(6, UsageFault_Handler)              \
  X(11, SVC_Handler)                    \
  X(12, DebugMon_Handler)               \
  X(14, PendSV_Handler)                 \
  X(15, SysTick_Handler)

#define FUELPUMP_G474_IRQS(X)        \
  X(0, WWDG)                         \
  X(1, PVD_PVM)                      \
  X(2, RTC_TAMP_LSECSS)              \
  X(3, RTC_WKUP)                     \
  X(4, FLASH)                        \
  X(5, RCC)                          \
  X(6, EXTI0)                        \
  X(7, EXTI1)                        \
  X(8, EXTI2)                        \
  X(9, EXTI3)                        \
  X(10, EXTI4)                       \
  X(11, DMA1_Channel1)               \
  X(12, DMA1_Channel2)               \
  X(13, DMA1_Channel3)               \
  X(14, DMA1_Channel4)               \
  X(15, DMA1_Channel5)               \
  X(16, DMA1_Channel6)               \
  X(17, DMA1_Channel7)               \
  X(18, ADC1_2)                      \
  X(19, USB_HP)                      \
  X(20, USB_LP)                      \
  X(21, FDCAN1_IT0)                  \
  X(22, FDCAN1_IT1)                  \
  X(23, EXTI9_5)                     \
  X(24, TIM1_BRK_TIM15)              \
  X(25, TIM1_UP_TIM16)               \
  X(26, TIM1_TRG_COM_TIM17)          \
  X(27, TIM1_CC)                     \
  X(28, TIM2)                        \
  X(29, TIM3)                        \
  X(30, TIM4)                        \
  X(31, I2C1_EV)                     \
  X(32, I2C1_ER)                     \
  X(33, I2C2_EV)                     \
  X(34, I2C2_ER)                     \
  X(35, SPI1)                        \
  X(36, SPI2)                        \
  X(37, USART1)                      \
  X(38, USART2)                      \
  X(39, USART3)                      \
  X(40, EXTI15_10)                   \
  X(41, RTC_Alarm)                   \
  X(42, USBWakeUp)                   \
  X(43, TIM8_BRK)                    \
  X(44, TIM8_UP)                     \
  X(45, TIM8_TRG_COM)                \
  X(46, TIM8_CC)                     \
  X(47, ADC3)                        \
  X(48, FMC)                         \
  X(49, LPTIM1)                      \
  X(50, TIM5)                        \
  X(51, SPI3)                        \
  X(52, UART4)                       \
  X(53, UART5)                       \
  X(54, TIM6_DAC)                    \
  X(55, TIM7_DAC)                    \
  X(56, DMA2_Channel1)               \
  X(57, DMA2_Channel2)               \
  X(58, DMA2_Channel3)               \
  X(59, DMA2_Channel4)               \
  X(60, DMA2_Channel5)               \
  X(61, ADC4)                        \
  X(62, ADC5)                        \
  X(63, UCPD1)                       \
  X(64, COMP1_2_3)                   \
  X(65, COMP4_5_6)                   \
  X(66, COMP7)                       \
  X(67, HRTIM1_Master)               \
  X(68, HRTIM1_TIMA)                 \
  X(69, HRTIM1_TIMB)                 \
  X(70, HRTIM1_TIMC)                 \
  X(71, HRTIM1_TIMD)                 \
  X(72, HRTIM1_TIME)                 \
  X(73, HRTIM1_FLT)                  \
  X(74, HRTIM1_TIMF)                 \
  X(75, CRS)                         \
  X(76, SAI1)                        \
  X(77, TIM20_BRK)                   \
  X(78, TIM20_UP)                    \
  X(79, TIM20_TRG_COM)               \
  X(80, TIM20_CC)                    \
  X(81, FPU)                         \
  X(82, I2C4_EV)                     \
  X(83, I2C4_ER)                     \
  X(84, SPI4)                        \
  /* 85: reserved on the G474 */     \
  X(86, FDCAN2_IT0)                  \
  X(87, FDCAN2_IT1)                  \
  X(88, FDCAN3_IT0)                  \
  X(89, FDCAN3_IT1)                  \
  X(90, RNG)                         \
  X(91, LPUART1)                     \
  X(92, I2C3_EV)                     \
  X(93, I2C3_ER)                     \
  X(94, DMAMUX_OVR)                  \
  X(95, QUADSPI)                     \
  X(96, DMA1_Channel8)               \
  X(97, DMA2_Channel6)               \
  X(98, DMA2_Channel7)               \
  X(99, DMA2_Channel8)               \
  X(100, CORDIC)                     \
  X(101, FMAC)

enum { kSystemVectors = 16, kInterruptLines = 102 };

#define DECLARE_SYSTEM(position, name) void name(void) __attribute__((weak, alias("unused_vector")));
#define DECLARE_IRQ(line, name) \
  void name##_IRQHandler(void) __attribute__((weak, alias("unused_vector")));
FUELPUMP_G474_SYSTEM_VECTORS(DECLARE_SYSTEM)
FUELPUMP_G474_IRQS(DECLARE_IRQ)

typedef void (*Vector)(void);

#define PLACE_SYSTEM(position, name) [position] = name,
#define PLACE_IRQ(line, name) [kSystemVectors + (line)] = name##_IRQHandler,

__attribute__((section(".isr_vector"), used))
const Vector g_stm32g474_vectors[kSystemVectors + kInterruptLines] = {
    [0] = (Vector)(uintptr_t)&__stack_top,
    [1] = Reset_Handler,
    FUELPUMP_G474_SYSTEM_VECTORS(PLACE_SYSTEM)
    FUELPUMP_G474_IRQS(PLACE_IRQ)
};

/* The linker script puts the table at the start of flash, where the core looks for it
 * when booting from main flash (VTOR reset value 0x08000000 through the boot alias). */
_Static_assert(sizeof(g_stm32g474_vectors) == (16 + 102) * 4, "vector table size");
