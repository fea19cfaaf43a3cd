# STM32G474xE pump controller (512 KiB flash, 128 KiB SRAM incl. 32 KiB CCM SRAM).
# Register definitions are our own (stm32g4_registers.hpp): Debian 12 has no STM32G4
# CMSIS device package. The *_config.hpp headers are pure (no register access) and are
# unit-tested on the host (tests/stm32g474).
include(${PROJECT_SOURCE_DIR}/cmake/FuelpumpFirmwareImage.cmake)

add_executable(fuelpump_stm32g474
  stm32g4_vectors.c
  stm32g4_board.cpp
  stm32g4_clock.cpp
  stm32g4_gpio.cpp
  stm32g4_pwm.cpp
  stm32g4_adc.cpp
  stm32g4_encoder.cpp
  stm32g4_fdcan.cpp
  stm32g4_iwdg.cpp
  stm32g4_command.cpp
  stm32g4_control.cpp
  stm32g4_main.cpp)
set_target_properties(fuelpump_stm32g474 PROPERTIES OUTPUT_NAME fuelpump-fw-stm32g474)
# hal/include: the portable CAN frame (fuelpump/hal/can_frame.hpp), header only.
target_include_directories(fuelpump_stm32g474 PRIVATE ${PROJECT_SOURCE_DIR}/hal/include)
target_link_libraries(fuelpump_stm32g474 PRIVATE fuelpump_cortex_m4 fuelpump_core fuelpump_warnings)

fuelpump_firmware_image(fuelpump_stm32g474
  LINKER_SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/stm32g474xe.ld
  FLASH_BYTES 524288   # 512 KiB
  RAM_BYTES 131072)    # SRAM1 80 + SRAM2 16 + CCM SRAM 32 KiB
