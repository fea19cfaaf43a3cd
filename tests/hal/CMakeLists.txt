# HAL tests (label: hal): CRC and E2E, codecs, receivers, DBC-vs-table consistency,
# the generated protocol README, the UDP transport (one process and across a fork),
# the candump log format and fuelpump-candump, make_bus, the firmware/plant links
# (lockstep bit identity),
# and a Cortex-M4F compile check of hal/protocol.
# Label vcan: the SocketCAN self-test, run on vcan0 inside the QEMU VM of tools/vcan-vm.

get_filename_component(FUELPUMP_HAL_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)

add_executable(fuelpump_hal_tests
  test_crc_e2e.cpp
  test_codec.cpp
  test_receiver.cpp
  test_dbc_consistency.cpp
  test_readme.cpp
  test_udp_bus.cpp
  test_candump.cpp
  test_make_bus.cpp
  test_links.cpp
  test_candump_tool.cpp)
target_link_libraries(fuelpump_hal_tests PRIVATE
  fuelpump_hal_linux fuelpump_dbc fuelpump_plant fuelpump_app fuelpump_warnings GTest::gtest_main)
target_compile_definitions(fuelpump_hal_tests PRIVATE
  FUELPUMP_PROTOCOL_DIR="${FUELPUMP_HAL_ROOT}/hal/protocol"
  FUELPUMP_CANDUMP_EXE="$<TARGET_FILE:fuelpump-candump>")
add_dependencies(fuelpump_hal_tests fuelpump-candump)
gtest_discover_tests(fuelpump_hal_tests PROPERTIES LABELS hal)

# The command lines of the rig's programs (hal/cli): bad values are exit 2.
add_executable(fuelpump_hal_cli_tests test_programs_cli.cpp)
target_link_libraries(fuelpump_hal_cli_tests PRIVATE fuelpump_hal fuelpump_warnings GTest::gtest_main)
target_compile_definitions(fuelpump_hal_cli_tests PRIVATE
  FUELPUMP_FRAME_EXE="$<TARGET_FILE:fuelpump-frame>"
  FUELPUMP_FW_EXE="$<TARGET_FILE:fuelpump-fw>"
  FUELPUMP_HIL_REPORT_EXE="$<TARGET_FILE:fuelpump-hil-report>")
add_dependencies(fuelpump_hal_cli_tests fuelpump-frame fuelpump-fw fuelpump-hil-report)
gtest_discover_tests(fuelpump_hal_cli_tests PROPERTIES LABELS hal)

# ---- hal/protocol on the Cortex-M4F: compiles warning-free with the target flags, and
# the objects need nothing from an OS, the heap or the exception runtime.
find_program(FUELPUMP_ARM_GXX arm-none-eabi-g++)
find_program(FUELPUMP_ARM_NM arm-none-eabi-nm)
find_program(FUELPUMP_ARM_SIZE arm-none-eabi-size)
if(FUELPUMP_ARM_GXX AND FUELPUMP_ARM_NM AND FUELPUMP_ARM_SIZE)
  get_target_property(_warn fuelpump_warnings INTERFACE_COMPILE_OPTIONS)
  get_target_property(_core_inc fuelpump_core INTERFACE_INCLUDE_DIRECTORIES)
  get_target_property(_app_inc fuelpump_app INTERFACE_INCLUDE_DIRECTORIES)
  string(JOIN " " _warn_str ${_warn})
  string(JOIN ":" _inc_str ${FUELPUMP_HAL_ROOT}/hal/include ${FUELPUMP_HAL_ROOT}/hal/protocol/include ${_core_inc} ${_app_inc})
  add_test(NAME hal.protocol_cortex_m4_compile
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/m4_protocol_check.sh
            ${FUELPUMP_ARM_GXX} ${FUELPUMP_ARM_NM} ${FUELPUMP_ARM_SIZE}
            ${CMAKE_CURRENT_BINARY_DIR}/m4_check "${_warn_str}" "${_inc_str}"
            ${FUELPUMP_HAL_ROOT}/hal/protocol/src/codec.cpp
            ${FUELPUMP_HAL_ROOT}/hal/protocol/src/e2e.cpp
            ${CMAKE_CURRENT_SOURCE_DIR}/m4_link_check.cpp)
  set_tests_properties(hal.protocol_cortex_m4_compile PROPERTIES LABELS hal TIMEOUT 120)
else()
  message(STATUS "arm-none-eabi-g++ not found: hal.protocol_cortex_m4_compile is not registered")
endif()

# ---- SocketCAN self-test on vcan0 inside the VM (label vcan), as tests/vcan does.
if(DEFINED FUELPUMP_VCAN_TESTS AND NOT FUELPUMP_VCAN_TESTS)
  return()
endif()

# Built from the sources (not the libraries) so it links -static even when
# FUELPUMP_SANITIZE adds -fsanitize to every target: the sanitizer runtimes cannot
# link statically, so those flags are dropped here as in tests/vcan.
add_executable(hal_socketcan_selftest hal_socketcan_selftest.cpp ${FUELPUMP_HAL_STATIC_SOURCES})
target_include_directories(hal_socketcan_selftest PRIVATE ${FUELPUMP_HAL_STATIC_INCLUDE_DIRS})
target_link_libraries(hal_socketcan_selftest PRIVATE fuelpump_warnings)
foreach(prop COMPILE_OPTIONS LINK_OPTIONS)
  get_target_property(opts hal_socketcan_selftest ${prop})
  if(opts)
    list(FILTER opts EXCLUDE REGEX "^-fsanitize")
    set_target_properties(hal_socketcan_selftest PROPERTIES ${prop} "${opts}")
  endif()
endforeach()
target_link_options(hal_socketcan_selftest PRIVATE -static)

get_filename_component(FUELPUMP_HAL_VCAN_VM ${FUELPUMP_HAL_ROOT}/tools/vcan-vm ABSOLUTE)
add_test(NAME vcan.hal_socketcan_selftest
  COMMAND ${FUELPUMP_HAL_VCAN_VM}
          --file $<TARGET_FILE:hal_socketcan_selftest>:/usr/local/bin/hal_socketcan_selftest
          --file ${CMAKE_CURRENT_SOURCE_DIR}/hal_vcan_selftest.sh
          -- hal_vcan_selftest.sh)
set_tests_properties(vcan.hal_socketcan_selftest PROPERTIES
  LABELS vcan
  TIMEOUT 300
  RESOURCE_LOCK vcan_vm
  FIXTURES_REQUIRED vcan_vm_cache)
