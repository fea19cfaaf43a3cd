# Per-target glue for the Cortex-M4F boards; cross builds only (cmake/arm-none-eabi.cmake).
#   qemu_mps2  QEMU -M mps2-an386: processor-in-the-loop runner (tools/pil/README.md)
#   stm32g474  the pump controller's MCU: startup, clock, driver stubs
set(FUELPUMP_KNOWN_BOARDS qemu_mps2 stm32g474)
set(FUELPUMP_BOARDS "${FUELPUMP_KNOWN_BOARDS}" CACHE STRING
  "Boards built by this cross build (subset of: ${FUELPUMP_KNOWN_BOARDS})")

add_subdirectory(cortex_m4)
add_subdirectory(pil)
foreach(board IN LISTS FUELPUMP_BOARDS)
  if(NOT board IN_LIST FUELPUMP_KNOWN_BOARDS)
    message(FATAL_ERROR "FUELPUMP_BOARDS: unknown board '${board}' (known: ${FUELPUMP_KNOWN_BOARDS})")
  endif()
  add_subdirectory(${board})
endforeach()
