/* STM32G474xE (RM0440 rev 4, section 2.4 "Embedded SRAM"; datasheet DS12288):
 *   0x08000000  512 KiB flash
 *   0x20000000   80 KiB SRAM1
 *   0x20014000   16 KiB SRAM2        contiguous with SRAM1: one 96 KiB region
 *   0x10000000   32 KiB CCM SRAM     on the I-bus and D-bus (zero wait state for code);
 *                                    also aliased at 0x20018000, right after SRAM2,
 *                                    which makes 128 KiB contiguous on the S-bus. We use
 *                                    the 0x10000000 address; never both for one object.
 * The stack grows down from the top of SRAM2 (0x20018000).
 * Sections and symbols follow firmware/targets/cortex_m4/cortex_m4_startup.c; code or
 * data for the CCM SRAM goes in a section named .ccmram.* (copied from flash at reset). */
ENTRY(Reset_Handler)

MEMORY
{
  FLASH  (rx)  : ORIGIN = 0x08000000, LENGTH = 512K
  RAM    (rwx) : ORIGIN = 0x20000000, LENGTH = 96K
  CCMRAM (rwx) : ORIGIN = 0x10000000, LENGTH = 32K
}

__stack_top = ORIGIN(RAM) + LENGTH(RAM);
__stack_size = 8K;

SECTIONS
{
  .isr_vector : { KEEP(*(.isr_vector)) } > FLASH

  .text :
  {
    *(.text .text.*)
    *(.rodata .rodata.*)
    /* Startup tables, read-only like the code: {load address, address, bytes} to copy
       and {address, bytes} to zero. */
    . = ALIGN(4);
    __copy_table_start = .;
    LONG(LOADADDR(.data))   LONG(ADDR(.data))   LONG(SIZEOF(.data))
    LONG(LOADADDR(.ccmram)) LONG(ADDR(.ccmram)) LONG(SIZEOF(.ccmram))
    __copy_table_end = .;
    __zero_table_start = .;
    LONG(ADDR(.bss))    LONG(SIZEOF(.bss))
    LONG(ADDR(.ccmbss)) LONG(SIZEOF(.ccmbss))
    __zero_table_end = .;
  } > FLASH

  .ARM.exidx : { *(.ARM.exidx* .gnu.linkonce.armexidx.*) } > FLASH

  .preinit_array :
  {
    __preinit_array_start = .;
    KEEP(*(.preinit_array*))
    __preinit_array_end = .;
  } > FLASH

  .init_array :
  {
    __init_array_start = .;
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    __init_array_end = .;
  } > FLASH

  .data :
  {
    . = ALIGN(4);
    *(.data .data.*)
    . = ALIGN(4);
  } > RAM AT > FLASH

  .ccmram :
  {
    . = ALIGN(4);
    *(.ccmram .ccmram.*)
    . = ALIGN(4);
  } > CCMRAM AT > FLASH

  .bss (NOLOAD) :
  {
    . = ALIGN(4);
    *(.bss .bss.*)
    *(COMMON)
    . = ALIGN(4);
  } > RAM

  .ccmbss (NOLOAD) :
  {
    . = ALIGN(4);
    *(.ccmbss .ccmbss.*)
    . = ALIGN(4);
  } > CCMRAM

  /* Neither copied nor zeroed: survives a software reset (fault record). */
  .noinit (NOLOAD) :
  {
    . = ALIGN(4);
    *(.noinit .noinit.*)
    . = ALIGN(4);
  } > RAM

  .stack_reserve (NOLOAD) :
  {
    . = ALIGN(8);
    . = . + __stack_size;
  } > RAM
}

ASSERT(ADDR(.stack_reserve) + SIZEOF(.stack_reserve) <= __stack_top, "RAM: .data + .bss + .noinit leave less than __stack_size for the stack")
