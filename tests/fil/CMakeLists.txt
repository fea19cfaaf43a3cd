# Firmware in the loop (label fil): the serial framing of the FIL link, and the
# Cortex-M4F image under qemu-system-arm as the rig's firmware node (tools/fil).
add_executable(fuelpump_fil_tests test_serial_frame.cpp)
target_link_libraries(fuelpump_fil_tests PRIVATE fuelpump_protocol fuelpump_warnings GTest::gtest_main)
gtest_discover_tests(fuelpump_fil_tests PROPERTIES LABELS fil)

# The FIL lockstep runs need the cross-built image (pil.build builds it with the PIL
# cross tree) and QEMU; each run takes tens of seconds of wall clock (the UART moves
# about one byte per 40-90 us under TCG on this machine: see tools/fil/README.md).
if(TARGET fuelpump_pil_target)
  set(fil_elf ${CMAKE_BINARY_DIR}/pil-target/fil/fuelpump-fil-m4f.elf)
  set(port 15600)
  foreach(ctrl pi smc pasmc)
    # pasmc through tools/hil --fw qemu-m4f, the others through tools/fil-run
    set(launcher ${PROJECT_SOURCE_DIR}/tools/fil-run)
    if(ctrl STREQUAL "pasmc")
      set(launcher ${PROJECT_SOURCE_DIR}/tools/hil)
    endif()
    add_test(NAME fil.lockstep_udp_${ctrl}
      COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/fil_lockstep.sh ${launcher}
              $<TARGET_FILE_DIR:fuelpump-sim> ${fil_elf} ${CMAKE_CURRENT_BINARY_DIR}/fil_${ctrl} ${ctrl} ${port})
    set_tests_properties(fil.lockstep_udp_${ctrl} PROPERTIES LABELS fil TIMEOUT 110
      FIXTURES_REQUIRED pil.build RESOURCE_LOCK fil_qemu)
    math(EXPR port "${port} + 10")
  endforeach()
  # bad CRC rejected and counted; engine controller killed -> safe stop within 50 ms
  # of simulated time; a new one -> restart (fil_safe_state.sh)
  add_test(NAME fil.safe_state_udp
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/fil_safe_state.sh $<TARGET_FILE_DIR:fuelpump-sim> ${fil_elf}
            ${CMAKE_CURRENT_BINARY_DIR}/fil_safe_state ${port})
  set_tests_properties(fil.safe_state_udp PROPERTIES LABELS fil TIMEOUT 110
    FIXTURES_REQUIRED pil.build RESOURCE_LOCK fil_qemu)
endif()
