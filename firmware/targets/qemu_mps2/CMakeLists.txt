# QEMU -M mps2-an386: the processor-in-the-loop board (see tools/pil/README.md).
include(${PROJECT_SOURCE_DIR}/cmake/FuelpumpFirmwareImage.cmake)

# Board support and the PIL runner, without a kernel: each PIL executable adds one.
add_library(fuelpump_qemu_mps2_pil OBJECT
  mps2_an386_vectors.c
  mps2_board.cpp
  mps2_semihosting.cpp
  mps2_systick_counter.cpp
  pil_main.cpp
  pil_measure.cpp
  pil_null_kernel.cpp)
target_include_directories(fuelpump_qemu_mps2_pil PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fuelpump_qemu_mps2_pil
  PUBLIC fuelpump_cortex_m4 fuelpump_pil_interface
  PRIVATE fuelpump_warnings)

# No libm in a PIL executable: newlib's sinf/expf/... differ from glibc's in the last
# bits, so host and target outputs would not be bit-identical. Same mechanism as the
# heap ban in ../cortex_m4: a call becomes an undefined __wrap_<name> at link time.
set(FUELPUMP_PIL_FORBIDDEN_LIBM
  sin cos tan asin acos atan atan2 sinh cosh tanh exp exp2 expm1 log log2 log10 log1p
  pow sqrt cbrt hypot fmod remainder erf erfc tgamma lgamma)
set(_libm ${FUELPUMP_PIL_FORBIDDEN_LIBM})
list(TRANSFORM _libm APPEND "f" OUTPUT_VARIABLE _libmf)
list(APPEND _libm ${_libmf} sincos sincosf)
list(TRANSFORM _libm PREPEND "-Wl,--wrap=")
target_link_options(fuelpump_qemu_mps2_pil INTERFACE ${_libm})

set(FUELPUMP_MPS2_LINKER_SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/mps2_an386.ld)
set(FUELPUMP_PIL_OUTPUT_DIR ${CMAKE_BINARY_DIR}/pil)

# fuelpump_pil_kernel(<name> SOURCES ... [INCLUDE_DIRECTORIES ...]
#                     [COMPILE_DEFINITIONS ...] [LINK_LIBRARIES ...])
# builds ${CMAKE_BINARY_DIR}/pil/pil_<name>.elf: the runner plus one kernel. The host
# tree writes these calls into the manifest it passes as FUELPUMP_PIL_MANIFEST
# (cmake/FuelpumpPil.cmake); EXCLUDE_FROM_ALL for a deliberately failing canary.
function(fuelpump_pil_kernel name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "EXCLUDE_FROM_ALL"
    "" "SOURCES;INCLUDE_DIRECTORIES;COMPILE_DEFINITIONS;LINK_LIBRARIES")
  if(arg_EXCLUDE_FROM_ALL)
    set(exclude EXCLUDE_FROM_ALL)
  endif()
  add_executable(pil_${name} ${exclude} ${arg_SOURCES})
  target_include_directories(pil_${name} PRIVATE ${arg_INCLUDE_DIRECTORIES})
  target_compile_definitions(pil_${name} PRIVATE ${arg_COMPILE_DEFINITIONS})
  # Both object libraries directly: objects of an object library reach only the
  # executables that link it themselves, not through another object library.
  target_link_libraries(pil_${name} PRIVATE fuelpump_qemu_mps2_pil fuelpump_cortex_m4
    fuelpump_warnings ${arg_LINK_LIBRARIES})
  set_target_properties(pil_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${FUELPUMP_PIL_OUTPUT_DIR})
  fuelpump_firmware_image(pil_${name}
    LINKER_SCRIPT ${FUELPUMP_MPS2_LINKER_SCRIPT}
    FLASH_BYTES 4194304   # "code" SSRAM
    RAM_BYTES 4194304
    NO_BINARIES)
endfunction()

if(FUELPUMP_PIL_MANIFEST)
  include(${FUELPUMP_PIL_MANIFEST})
else()
  # A cross build of its own (preset qemu-mps2) builds the harness's probe kernel.
  fuelpump_pil_kernel(probe SOURCES ${PROJECT_SOURCE_DIR}/firmware/targets/pil/probe/pil_probe_kernel.cpp)
endif()

# Must not link: they prove that the bans work (tests pil.no_heap and pil.no_libm).
fuelpump_pil_kernel(heap_canary EXCLUDE_FROM_ALL
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/heap_canary_kernel.cpp)
fuelpump_pil_kernel(libm_canary EXCLUDE_FROM_ALL
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/libm_canary_kernel.cpp)

# Firmware in the loop (tools/fil/README.md): the whole application on UART0, the
# rig's firmware node under qemu-system-arm. Built in every cross build of this
# board (the host tree's pil-target included): ${CMAKE_BINARY_DIR}/fil/fuelpump-fil-m4f.elf.
# The portable protocol sources are compiled in directly (the cross build does not
# add hal/); the link bans heap, exceptions and libm as for the PIL images.
add_executable(fuelpump_fil_m4f
  fil_main.cpp
  mps2_an386_vectors.c
  mps2_uart.cpp
  mps2_board.cpp
  mps2_semihosting.cpp
  ${PROJECT_SOURCE_DIR}/hal/protocol/src/codec.cpp
  ${PROJECT_SOURCE_DIR}/hal/protocol/src/e2e.cpp)
target_include_directories(fuelpump_fil_m4f PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}
  ${PROJECT_SOURCE_DIR}/hal/include
  ${PROJECT_SOURCE_DIR}/hal/protocol/include
  ${PROJECT_SOURCE_DIR}/firmware/app/include)
target_link_libraries(fuelpump_fil_m4f PRIVATE fuelpump_cortex_m4 fuelpump_core fuelpump_warnings)
target_link_options(fuelpump_fil_m4f PRIVATE ${_libm})
set_target_properties(fuelpump_fil_m4f PROPERTIES OUTPUT_NAME fuelpump-fil-m4f
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fil)
fuelpump_firmware_image(fuelpump_fil_m4f
  LINKER_SCRIPT ${FUELPUMP_MPS2_LINKER_SCRIPT}
  FLASH_BYTES 4194304
  RAM_BYTES 4194304
  NO_BINARIES)
