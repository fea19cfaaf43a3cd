# Real SocketCAN tests on vcan0, run inside a QEMU VM by tools/vcan-vm (the host kernel
# may lack CAN).  Label `vcan`; they share the RESOURCE_LOCK `vcan_vm`, so ctest -j runs
# one VM at a time.  The first run fetches Debian's kernel package (about 70 MB) into
# build/vcan-vm-cache (or $FUELPUMP_VCAN_CACHE); later runs boot from the cache.
# FUELPUMP_VCAN_NATIVE=1 runs them on the host's own vcan0 instead (see
# tools/vcan_vm/README.md). KVM or TCG: a probe boot decides once per machine boot
# (cached in the cache's accel/); FUELPUMP_VCAN_ACCEL=tcg|kvm overrides it.

option(FUELPUMP_VCAN_TESTS "Register the vcan (QEMU SocketCAN) tests" ON)
if(NOT FUELPUMP_VCAN_TESTS)
  return()
endif()

get_filename_component(FUELPUMP_VCAN_VM ${CMAKE_CURRENT_SOURCE_DIR}/../../tools/vcan-vm ABSOLUTE)

add_executable(vcan_socketcan_test vcan_socketcan_test.cpp)
target_link_libraries(vcan_socketcan_test PRIVATE fuelpump_warnings)
# Static, so the guest needs no libstdc++.  Sanitizers cannot link statically: drop
# the -fsanitize flags that FUELPUMP_SANITIZE adds to every target.
foreach(prop COMPILE_OPTIONS LINK_OPTIONS)
  get_target_property(opts vcan_socketcan_test ${prop})
  if(opts)
    list(FILTER opts EXCLUDE REGEX "^-fsanitize")
    set_target_properties(vcan_socketcan_test PROPERTIES ${prop} "${opts}")
  endif()
endforeach()
target_link_options(vcan_socketcan_test PRIVATE -static)

set(vcan_bin $<TARGET_FILE:vcan_socketcan_test>:/usr/local/bin/vcan_socketcan_test)

# Fetches the kernel and builds the initramfs once; the other tests need it.
add_test(NAME vcan.vm_prepare COMMAND ${FUELPUMP_VCAN_VM} --prepare)
add_test(NAME vcan.vm_check COMMAND ${FUELPUMP_VCAN_VM} --check)
add_test(NAME vcan.socketcan_selftest
  COMMAND ${FUELPUMP_VCAN_VM} --file ${vcan_bin} -- vcan_socketcan_test selftest)
add_test(NAME vcan.candump_interop
  COMMAND ${FUELPUMP_VCAN_VM} --file ${vcan_bin}
          --file ${CMAKE_CURRENT_SOURCE_DIR}/interop.sh -- interop.sh)
add_test(NAME vcan.runner_errors
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/runner_errors.sh ${FUELPUMP_VCAN_VM})
# KVM only when a probe guest reached /init under it; else TCG (and said).
add_test(NAME vcan.accel_probe
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/accel_probe.sh ${FUELPUMP_VCAN_VM})

set(vcan_tests vcan.vm_check vcan.socketcan_selftest vcan.candump_interop vcan.runner_errors vcan.accel_probe)
set_tests_properties(vcan.vm_prepare ${vcan_tests} PROPERTIES
  LABELS vcan
  TIMEOUT 300
  RESOURCE_LOCK vcan_vm)
set_tests_properties(vcan.vm_prepare PROPERTIES FIXTURES_SETUP vcan_vm_cache)
set_tests_properties(${vcan_tests} PROPERTIES FIXTURES_REQUIRED vcan_vm_cache)

# The HIL rig on real SocketCAN (the HIL issue): three processes on vcan0 in the VM,
# lockstep Case 3 bit-identical to the host's fuelpump-sim, plus cansend/candump
# interop. The binaries are dynamic (the runner copies their libraries); sanitizer
# builds skip it (their runtimes do not run in the VM's minimal userland).
if(NOT FUELPUMP_SANITIZE)
  add_test(NAME vcan.hil_reference
    COMMAND fuelpump-sim --case 3 --csv ${CMAKE_CURRENT_BINARY_DIR}/case3_pasmc.csv)
  set_tests_properties(vcan.hil_reference PROPERTIES LABELS vcan FIXTURES_SETUP vcan_hil_ref)
  set(hil_files)
  foreach(t fuelpump-fw fuelpump-plant fuelpump-engine fuelpump-hil-report fuelpump-frame)
    list(APPEND hil_files --file $<TARGET_FILE:${t}>:/usr/local/bin/${t})
  endforeach()
  add_test(NAME vcan.hil_lockstep_case3
    COMMAND ${FUELPUMP_VCAN_VM} --timeout 240 ${hil_files}
            --file ${PROJECT_SOURCE_DIR}/tools/hil:/hil/hil
            --file ${PROJECT_SOURCE_DIR}/tools/scenarios:/scenarios
            --file ${CMAKE_CURRENT_BINARY_DIR}/case3_pasmc.csv:/ref/case3_pasmc.csv
            --file ${CMAKE_CURRENT_SOURCE_DIR}/hil_in_vm.sh:/usr/local/bin/hil_in_vm.sh
            -- hil_in_vm.sh)
  set_tests_properties(vcan.hil_lockstep_case3 PROPERTIES
    LABELS vcan TIMEOUT 300 RESOURCE_LOCK vcan_vm FIXTURES_REQUIRED "vcan_vm_cache;vcan_hil_ref")
endif()
