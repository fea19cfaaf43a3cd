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
  # also on the Cortex-M3 (soft float): the harness on the second board
  CPUS m4f m3
  # 20 kHz at 170 MHz leaves 8500 cycles per period; the probe must stay far below.
  BUDGET_INSNS 400)

# The probe in integer arithmetic (fuelpump/core/fixed): the integer-only kernel of the
# harness. Bit-identical on the host through g++ and clang++ at -O0 and -O2, on the
# Cortex-M4F and on the Cortex-M3; its step must contain no soft-float call and no
# float instruction (INTEGER_STEP: tools/pil/step_calls after each target link).
set(fixed_probe_kernel ${PROJECT_SOURCE_DIR}/firmware/targets/pil/fixed_probe/pil_fixed_probe_kernel.cpp)
fuelpump_add_pil_test(fixed_probe
  KERNEL_SOURCES ${fixed_probe_kernel}
  TRACE_GENERATOR fixed_probe_trace_generator.cpp ${fixed_probe_kernel}
  INCLUDE_DIRECTORIES ${PROJECT_SOURCE_DIR}/firmware/targets/pil/fixed_probe
  LINK_LIBRARIES fuelpump_core
  STEPS 100000
  OUTPUT_FORMAT "<6i2I"
  CPUS m4f m3
  INTEGER_STEP
  HOST_VARIANTS
  # the issue's budget of the fixed current-loop step on the Cortex-M3 (a third of a
  # 50 us period at 120 MHz), on both CPUs; the figure against the float probe (116
  # instructions on the M4F) is in tools/pil/README.md
  BUDGET_INSNS 2000
  M3_COST_ARGS --budget-insns 2000)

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
    COST_ARGS --outputs <TARGET_OUTPUT>
      --format "<12fI" --flag-field 12 --slow-bit 2 --budget-fast 1500 --budget-slow 5000
    # float on the Cortex-M3 (soft float, libgcc): the cost the fixed build is compared
    # with; reported, no budget (it is not the M3's arithmetic)
    CPUS m4f m3
    M3_COST_ARGS --outputs <TARGET_OUTPUT> --format "<12fI" --flag-field 12 --slow-bit 2
      --period-us 50 --clock-mhz 120
    TIMEOUT 300)
  target_link_libraries(pil_trace_drive_${ctrl} PRIVATE fuelpump_closed_loop)
endforeach()
# Every trace generator parses its command line with parse_generator_args
# (tools/pil/include/fuelpump/pil/host_trace_io.hpp): a step count that is not a whole
# number in [1, 1e9] is refused with status 2 (before, "0" ran a scenario of 2^64 - 1 steps).
add_test(NAME pil.trace_generator_refuses_bad_steps
  COMMAND sh -c "for n in 0 12x -5 99999999999 ''; do $0 \"$1/t.bin\" \"$n\" 2>/dev/null; rc=$?; \
[ $rc -eq 2 ] || { echo \"steps '$n': status $rc, not 2\"; exit 1; }; done; echo ok"
    $<TARGET_FILE:pil_trace_drive_pasmc> ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(pil.trace_generator_refuses_bad_steps PROPERTIES LABELS pil)

# The fixed-point drive (FixedDrive::step), one PIL test per controller: raw integer
# records, the trace from fuelpump-sim --arith fixed over the same scenario. Integer-only
# step (INTEGER_STEP), bit-identical on the host (g++, clang++, -O0, -O2), the
# Cortex-M4F and the Cortex-M3. Budgets (the issue's): the fixed PASMC current-loop step
# <= 2000 instructions on the Cortex-M3; fixed vs float on the M4F is tools/pil-cost's.
set(drive_fixed_kernel ${PROJECT_SOURCE_DIR}/firmware/targets/pil/drive_fixed/pil_drive_fixed_kernel.cpp)
foreach(ctrl IN ITEMS pi smc pasmc)
  if(ctrl STREQUAL "pi")
    set(id 0)
  elseif(ctrl STREQUAL "smc")
    set(id 1)
  else()
    set(id 2)
  endif()
  fuelpump_add_pil_test(drive_fixed_${ctrl}
    KERNEL_SOURCES ${drive_fixed_kernel}
    TRACE_GENERATOR drive_fixed_trace_generator.cpp ${drive_fixed_kernel}
    INCLUDE_DIRECTORIES ${PROJECT_SOURCE_DIR}/firmware/targets/pil/drive_fixed
    COMPILE_DEFINITIONS FUELPUMP_PIL_CONTROLLER=${id}
    LINK_LIBRARIES fuelpump_core
    STEPS 104000
    OUTPUT_FORMAT "<12i2I"
    CPUS m4f m3
    INTEGER_STEP
    HOST_VARIANTS
    # split by the slow-loop flag (field 12, bit 2)
    COST_ARGS --outputs <TARGET_OUTPUT> --format "<12i2I" --flag-field 12 --slow-bit 2
    M3_COST_ARGS --outputs <TARGET_OUTPUT> --format "<12i2I" --flag-field 12 --slow-bit 2
      --clock-mhz 120
    TIMEOUT 300)
  target_link_libraries(pil_trace_drive_fixed_${ctrl} PRIVATE fuelpump_closed_loop)
endforeach()
# The issue's budget of the fixed PASMC current-loop step on the Cortex-M3: <= 2000
# instructions (a third of a 50 us period at 120 MHz). Met since issue 10's sixth cost round
# (1983 at most, docs/fixed_point.md): in the default suite (label pil) as a regression check of
# the deterministic instruction count. Until that round it failed and was label `budget`,
# outside the default suite.
if(TARGET pil_trace_drive_fixed_pasmc)
  add_test(NAME pil.drive_fixed_pasmc.m3.budget
    COMMAND ${FUELPUMP_PYTHON3} ${PROJECT_SOURCE_DIR}/tools/pil/cost_table
      ${CMAKE_CURRENT_BINARY_DIR}/pil_drive_fixed_pasmc/m3/cost.bin --cpu m3 --name drive_fixed_pasmc.m3
      --outputs ${CMAKE_CURRENT_BINARY_DIR}/pil_drive_fixed_pasmc/m3/target_output.bin --format "<12i2I"
      --flag-field 12 --slow-bit 2 --clock-mhz 120 --budget-fast 2000)
  set_tests_properties(pil.drive_fixed_pasmc.m3.budget PROPERTIES
    FIXTURES_REQUIRED pil.drive_fixed_pasmc.m3.target LABELS pil)
endif()
# The issue's other budget: on the Cortex-M4F the fixed current-loop step no slower than
# 1.5x the float one (largest current-loop step of each over the trace), per controller.
# Met since the sixth cost round (PI 1.41x, SMC 1.46x, PASMC 1.49x; docs/fixed_point.md): label pil.
foreach(ctrl IN ITEMS pi smc pasmc)
  if(TARGET pil_trace_drive_fixed_${ctrl} AND TARGET pil_trace_drive_${ctrl})
    add_test(NAME pil.drive_fixed_${ctrl}.m4f_ratio.budget
      COMMAND ${FUELPUMP_PYTHON3} ${PROJECT_SOURCE_DIR}/tools/pil/cost_ratio
        --fixed ${CMAKE_CURRENT_BINARY_DIR}/pil_drive_fixed_${ctrl} --float ${CMAKE_CURRENT_BINARY_DIR}/pil_drive_${ctrl}
        --name ${ctrl} --cpu m4f --max-ratio 1.5)
    set_tests_properties(pil.drive_fixed_${ctrl}.m4f_ratio.budget PROPERTIES
      FIXTURES_REQUIRED "pil.drive_fixed_${ctrl}.target;pil.drive_${ctrl}.target" LABELS pil)
  endif()
endforeach()

# The application's fixed-point drive path (ArithDrive::step_fixed: the float32 frame
# fields through the integer float boundary, core/fixed_float_bits.hpp, FixedDrive::step,
# the duties back to float32), one PIL test per controller: integer-only step
# (INTEGER_STEP, on the Cortex-M3 no soft-float call), bit-identical on the host,
# the Cortex-M4F and the Cortex-M3. The trace is fuelpump-sim
# --arith fixed's; the generator checks the kernel against the simulator and against
# FixedDriveFloat (the double-based boundary) on every period.
set(arith_drive_fixed_kernel ${PROJECT_SOURCE_DIR}/firmware/targets/pil/arith_drive_fixed/pil_arith_drive_fixed_kernel.cpp)
foreach(ctrl IN ITEMS pi smc pasmc)
  if(ctrl STREQUAL "pi")
    set(id 0)
  elseif(ctrl STREQUAL "smc")
    set(id 1)
  else()
    set(id 2)
  endif()
  fuelpump_add_pil_test(arith_drive_fixed_${ctrl}
    KERNEL_SOURCES ${arith_drive_fixed_kernel}
    TRACE_GENERATOR arith_drive_fixed_trace_generator.cpp ${arith_drive_fixed_kernel}
    INCLUDE_DIRECTORIES
      ${PROJECT_SOURCE_DIR}/firmware/targets/pil/arith_drive_fixed
      ${PROJECT_SOURCE_DIR}/firmware/app/include
    COMPILE_DEFINITIONS FUELPUMP_PIL_CONTROLLER=${id}
    LINK_LIBRARIES fuelpump_core
    STEPS 104000
    OUTPUT_FORMAT "<7fI"
    CPUS m4f m3
    INTEGER_STEP
    # the issue's identity of the fixed build through g++ and clang++ at -O0 and -O2 holds
    # for the kernel as the application runs it, boundary included, not only for
    # FixedDrive alone (drive_fixed_*)
    HOST_VARIANTS
    # split by the slow-loop flag (field 7, bit 2)
    COST_ARGS --outputs <TARGET_OUTPUT> --format "<7fI" --flag-field 7 --slow-bit 2
    M3_COST_ARGS --outputs <TARGET_OUTPUT> --format "<7fI" --flag-field 7 --slow-bit 2 --clock-mhz 120
    TIMEOUT 300)
  target_link_libraries(pil_trace_arith_drive_fixed_${ctrl} PRIVATE fuelpump_closed_loop fuelpump_app)
endforeach()

# The whole application fast step, one PIL test per controller: FirmwareApp::on_command
# of the period's command frames (carried in the record), then FirmwareApp::fast_step
# (sensor gate, command timeouts, Drive::step, output checks, telemetry). The trace is
# fuelpump-sim's closed loop over the same scenario; the portable protocol sources are
# compiled into the kernel (the cross tree has no hal/ targets).
set(app_kernel
  ${PROJECT_SOURCE_DIR}/firmware/targets/pil/app/pil_app_kernel.cpp
  ${PROJECT_SOURCE_DIR}/hal/protocol/src/codec.cpp
  ${PROJECT_SOURCE_DIR}/hal/protocol/src/e2e.cpp)
foreach(ctrl IN ITEMS pi smc pasmc)
  if(ctrl STREQUAL "pi")
    set(id 0)
  elseif(ctrl STREQUAL "smc")
    set(id 1)
  else()
    set(id 2)
  endif()
  fuelpump_add_pil_test(app_${ctrl}
    KERNEL_SOURCES ${app_kernel}
    # the generator gets the protocol from fuelpump_app (below), not compiled in twice
    TRACE_GENERATOR app_trace_generator.cpp ${PROJECT_SOURCE_DIR}/firmware/targets/pil/app/pil_app_kernel.cpp
    INCLUDE_DIRECTORIES
      ${PROJECT_SOURCE_DIR}/firmware/targets/pil/app
      ${PROJECT_SOURCE_DIR}/firmware/app/include
      ${PROJECT_SOURCE_DIR}/hal/include
      ${PROJECT_SOURCE_DIR}/hal/protocol/include
    COMPILE_DEFINITIONS FUELPUMP_PIL_CONTROLLER=${id}
    LINK_LIBRARIES fuelpump_core
    STEPS 104000
    OUTPUT_FORMAT "<6f4I"
    # split by the slow-loop flag (field 9, bit 2) and the command-frame flag (bit 1)
    COST_ARGS --outputs <TARGET_OUTPUT>
      --format "<6f4I" --flag-field 9 --slow-bit 2 --command-bit 1
    # every period's work, slow loop and command frames included, within the 50 us
    # period at 170 MHz (8500 cycles, one instruction per cycle): telemetry encoding is
    # the main loop's, never the fast step's
    BUDGET_INSNS 8500
    TIMEOUT 300)
  target_link_libraries(pil_trace_app_${ctrl} PRIVATE fuelpump_closed_loop fuelpump_app)
  target_include_directories(pil_trace_app_${ctrl} PRIVATE ${PROJECT_SOURCE_DIR}/tools/hil_rig)
endforeach()

# The issue's budget of the PASMC application fast step on the Cortex-M4F, the work of
# every PWM period without a command frame: <= 1800 instructions (1783 at most since the
# checks that do not need the PWM rate run at the slow tick; README, "Cost on the MCU").
# It is met, so it runs in the default suite (label pil); the budgets still unmet (the
# fixed drive's) keep label `budget`: `ctest --test-dir build/host -L budget`.
if(TARGET pil_trace_app_pasmc)
  add_test(NAME pil.app_pasmc.budget
    COMMAND ${FUELPUMP_PYTHON3} ${PROJECT_SOURCE_DIR}/tools/pil/cost_table
      ${CMAKE_CURRENT_BINARY_DIR}/pil_app_pasmc/cost.bin --name app_pasmc
      --outputs ${CMAKE_CURRENT_BINARY_DIR}/pil_app_pasmc/target_output.bin --format "<6f4I"
      --flag-field 9 --slow-bit 2 --command-bit 1 --budget-fast-no-command 1800)
  set_tests_properties(pil.app_pasmc.budget PROPERTIES FIXTURES_REQUIRED pil.app_pasmc.target LABELS pil)
endif()

# The same application fast step with the fixed-point drive (AppConfig::arith = kFixed;
# its float boundary, fixed_drive_float.hpp, is part of the application), on the M4F and
# the M3: the cost of the fixed image per period, reported beside the float one
# (tools/pil-cost --arith fixed); no budget (the fixed drive's own is on drive_fixed_*).
foreach(ctrl IN ITEMS pi smc pasmc)
  if(ctrl STREQUAL "pi")
    set(id 0)
  elseif(ctrl STREQUAL "smc")
    set(id 1)
  else()
    set(id 2)
  endif()
  fuelpump_add_pil_test(app_fixed_${ctrl}
    KERNEL_SOURCES ${app_kernel}
    TRACE_GENERATOR app_trace_generator.cpp ${PROJECT_SOURCE_DIR}/firmware/targets/pil/app/pil_app_kernel.cpp
    INCLUDE_DIRECTORIES
      ${PROJECT_SOURCE_DIR}/firmware/targets/pil/app
      ${PROJECT_SOURCE_DIR}/firmware/app/include
      ${PROJECT_SOURCE_DIR}/hal/include
      ${PROJECT_SOURCE_DIR}/hal/protocol/include
    COMPILE_DEFINITIONS FUELPUMP_PIL_CONTROLLER=${id} FUELPUMP_PIL_ARITH_FIXED=1
    LINK_LIBRARIES fuelpump_core
    STEPS 104000
    OUTPUT_FORMAT "<6f4I"
    CPUS m4f m3
    # the fixed image's whole fast step, also through g++ -O0 and clang++ -O0 / -O2
    HOST_VARIANTS
    COST_ARGS --outputs <TARGET_OUTPUT> --format "<6f4I" --flag-field 9 --slow-bit 2 --command-bit 1
    M3_COST_ARGS --outputs <TARGET_OUTPUT> --format "<6f4I" --flag-field 9 --slow-bit 2 --command-bit 1
      --clock-mhz 120
    TIMEOUT 300)
  target_link_libraries(pil_trace_app_fixed_${ctrl} PRIVATE fuelpump_closed_loop fuelpump_app)
  target_include_directories(pil_trace_app_fixed_${ctrl} PRIVATE ${PROJECT_SOURCE_DIR}/tools/hil_rig)
endforeach()

# An open phase mid-run (issue 10/11: the five-phase path on the MCU): the application's
# drive (ArithDrive) over fuelpump-sim's closed loop of tools/scenarios/pil_trace.toml
# with phase b1 opened in the plant at 3.0 s; the record carries the phase the fault
# monitor found open, and the kernel's step puts the drive in five-phase mode as the
# fault hook does. PASMC. Fixed: integer-only step (INTEGER_STEP), bit-identical on the
# host (g++, clang++, -O0, -O2), the Cortex-M4F and the Cortex-M3; float on the M4F.
# The generator fails unless the kernel equals the simulator on every period and the
# drive ran on five phases.
set(open_phase_kernel ${PROJECT_SOURCE_DIR}/firmware/targets/pil/open_phase/pil_open_phase_kernel.cpp)
foreach(arith IN ITEMS fixed float)
  if(arith STREQUAL "fixed")
    set(fixed 1)
    set(cpus m4f m3)
    set(integer INTEGER_STEP HOST_VARIANTS)
  else()
    set(fixed 0)
    set(cpus m4f)
    set(integer)
  endif()
  fuelpump_add_pil_test(open_phase_${arith}_pasmc
    KERNEL_SOURCES ${open_phase_kernel}
    TRACE_GENERATOR open_phase_trace_generator.cpp ${open_phase_kernel}
    INCLUDE_DIRECTORIES
      ${PROJECT_SOURCE_DIR}/firmware/targets/pil/open_phase
      ${PROJECT_SOURCE_DIR}/firmware/app/include
    COMPILE_DEFINITIONS FUELPUMP_PIL_CONTROLLER=2 FUELPUMP_PIL_ARITH_FIXED=${fixed}
    LINK_LIBRARIES fuelpump_core
    STEPS 104000
    OUTPUT_FORMAT "<7fiI"
    CPUS ${cpus}
    ${integer}
    # split by the slow-loop flag (field 8, bit 2)
    COST_ARGS --outputs <TARGET_OUTPUT> --format "<7fiI" --flag-field 8 --slow-bit 2
    M3_COST_ARGS --outputs <TARGET_OUTPUT> --format "<7fiI" --flag-field 8 --slow-bit 2 --clock-mhz 120
    TIMEOUT 300)
  target_link_libraries(pil_trace_open_phase_${arith}_pasmc PRIVATE fuelpump_closed_loop fuelpump_app)
endforeach()
# The cost of each open-phase run split by the drive's mode (output field 7, the open
# phase; -1 six phases): a report per CPU, no budget.
foreach(run IN ITEMS open_phase_fixed_pasmc open_phase_fixed_pasmc/m3 open_phase_float_pasmc)
  string(REPLACE "/" "." test ${run})
  set(cpu m4f)
  if(run MATCHES "/m3$")
    set(cpu m3)
  endif()
  string(REGEX REPLACE "/m3$" "" kernel ${run})
  if(TARGET pil_trace_${kernel})
    add_test(NAME pil.${test}.five_phase_cost
      COMMAND ${FUELPUMP_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/five_phase_cost
        ${CMAKE_CURRENT_BINARY_DIR}/pil_${run}/cost.bin --outputs ${CMAKE_CURRENT_BINARY_DIR}/pil_${run}/target_output.bin
        --format "<7fiI" --mode-field 7 --flag-field 8 --slow-bit 2 --name ${test} --cpu ${cpu})
    set_tests_properties(pil.${test}.five_phase_cost PROPERTIES FIXTURES_REQUIRED pil.${test}.target LABELS pil)
  endif()
endforeach()
