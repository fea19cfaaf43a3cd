# Processor-in-the-loop tests: each kernel runs on the host and on the Cortex-M4F under
# QEMU over the same trace; outputs must be bit-identical (tools/pil/README.md).
include(${PROJECT_SOURCE_DIR}/cmake/FuelpumpPil.cmake)

fuelpump_pil_available(pil_available)
if(NOT pil_available)
  return()
endif()

# The harness's own probe: Park + PI + voltage limit + own sin/cos. Its trace comes from
# a closed loop of the host kernel with a motor model, so the generator links the kernel.
set(probe_kernel ${PROJECT_SOURCE_DIR}/firmware/targets/pil/probe/pil_probe_kernel.cpp)
fuelpump_add_pil_test(probe
  KERNEL_SOURCES ${probe_kernel}
  TRACE_GENERATOR probe_trace_generator.cpp ${probe_kernel}
  INCLUDE_DIRECTORIES ${PROJECT_SOURCE_DIR}/firmware/targets/pil/probe
  STEPS 100000
  OUTPUT_FORMAT "<6fI"
  # 20 kHz at 170 MHz leaves 8500 cycles per period; the probe must stay far below.
  BUDGET_INSNS 400)

# The control core, one PIL test per controller: the trace is fuelpump-sim's own
# closed loop (plant emulator) over tools/scenarios/pil_trace.toml (5.2 s).
set(drive_kernel ${PROJECT_SOURCE_DIR}/firmware/targets/pil/drive/pil_drive_kernel.cpp)
foreach(ctrl IN ITEMS pi smc pasmc)
  if(ctrl STREQUAL "pi")
    set(id 0)
  elseif(ctrl STREQUAL "smc")
    set(id 1)
  else()
    set(id 2)
  endif()
  fuelpump_add_pil_test(drive_${ctrl}
    KERNEL_SOURCES ${drive_kernel}
    TRACE_GENERATOR drive_trace_generator.cpp ${drive_kernel}
    INCLUDE_DIRECTORIES ${PROJECT_SOURCE_DIR}/firmware/targets/pil/drive
    COMPILE_DEFINITIONS FUELPUMP_PIL_CONTROLLER=${id}
    LINK_LIBRARIES fuelpump_core
    STEPS 104000
    OUTPUT_FORMAT "<12fI"
    # split by the slow-loop flag (field 12, bit 2) against the issue's budgets
    # (instruction counts under -icount are exact and repeatable, not timings)
    COST_ARGS --outputs ${CMAKE_CURRENT_BINARY_DIR}/pil_drive_${ctrl}/target_output.bin
      --format "<12fI" --flag-field 12 --slow-bit 2 --budget-fast 1500 --budget-slow 5000
    TIMEOUT 300)
  target_link_libraries(pil_trace_drive_${ctrl} PRIVATE fuelpump_closed_loop)
endforeach()
