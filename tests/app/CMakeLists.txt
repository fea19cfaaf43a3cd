# The firmware's application loop (firmware/app): states, lockstep, safe stop and
# recovery, rejected frames; and the HIL rig on the user-space UDP transport
# (label hil).
add_executable(fuelpump_app_tests test_firmware_app.cpp test_app_fake_board.cpp)
target_link_libraries(fuelpump_app_tests PRIVATE fuelpump_app fuelpump_warnings GTest::gtest_main)
target_include_directories(fuelpump_app_tests PRIVATE ${PROJECT_SOURCE_DIR}/tools/hil_rig)
gtest_discover_tests(fuelpump_app_tests PROPERTIES LABELS hil)

# The application's fixed-point drive (ArithDrive, integer float boundary) bit for bit
# core::fixed::FixedDriveFloat's on the same samples.
add_executable(fuelpump_arith_drive_tests test_arith_drive.cpp)
target_link_libraries(fuelpump_arith_drive_tests PRIVATE fuelpump_app fuelpump_warnings GTest::gtest_main)
gtest_discover_tests(fuelpump_arith_drive_tests PROPERTIES LABELS firmware)

# Lockstep over UDP: tools/hil's run.csv and metrics.json bit-identical to
# fuelpump-sim's, for each controller.
foreach(ctrl pi smc pasmc)
  set(dir ${CMAKE_CURRENT_BINARY_DIR}/hil_${ctrl})
  add_test(NAME hil.lockstep_udp_${ctrl}
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/hil_lockstep.sh ${PROJECT_SOURCE_DIR}/tools/hil
            $<TARGET_FILE_DIR:fuelpump-sim> ${dir} ${ctrl})
  # also `timing`: the lockstep mode never misses (whatever the host load)
  set_tests_properties(hil.lockstep_udp_${ctrl} PROPERTIES LABELS "hil;timing" TIMEOUT 120 RESOURCE_LOCK hil_udp_ports)
endforeach()
# The fast lockstep (tools/bench-rig): plant and firmware pinned at SCHED_FIFO, the
# engine controller beside the firmware, spinning receives that sleep after 100 us;
# the same bit identity (without the privilege hal/rt falls back to SCHED_OTHER and says so).
set(dir ${CMAKE_CURRENT_BINARY_DIR}/hil_fast_pasmc)
add_test(NAME hil.lockstep_udp_fast_pasmc
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/hil_lockstep.sh ${PROJECT_SOURCE_DIR}/tools/hil
          $<TARGET_FILE_DIR:fuelpump-sim> ${dir} pasmc --priority 80 --spin-us 100)
set_tests_properties(hil.lockstep_udp_fast_pasmc PROPERTIES LABELS hil TIMEOUT 120 RESOURCE_LOCK hil_udp_ports)
# The same with the fixed-point core (--arith fixed): over the bus bit-identical to
# fuelpump-sim --arith fixed.
foreach(ctrl pi smc pasmc)
  set(dir ${CMAKE_CURRENT_BINARY_DIR}/hil_fixed_${ctrl})
  add_test(NAME hil.lockstep_udp_fixed_${ctrl}
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/hil_lockstep_fixed.sh ${PROJECT_SOURCE_DIR}/tools/hil
            $<TARGET_FILE_DIR:fuelpump-sim> ${dir} ${ctrl})
  set_tests_properties(hil.lockstep_udp_fixed_${ctrl} PROPERTIES LABELS hil TIMEOUT 120 RESOURCE_LOCK hil_udp_ports)
endforeach()
add_test(NAME hil.emulator_killed_and_restarted
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/hil_kill_restart.sh $<TARGET_FILE_DIR:fuelpump-sim>
          ${CMAKE_CURRENT_BINARY_DIR}/hil_kill)
set_tests_properties(hil.emulator_killed_and_restarted PROPERTIES LABELS hil TIMEOUT 120 RESOURCE_LOCK hil_udp_ports)

# The engine controller's FuelCommand: out-of-range demands refused, not clamped.
add_executable(fuelpump_engine_link_tests test_engine_link.cpp)
target_link_libraries(fuelpump_engine_link_tests PRIVATE fuelpump_app fuelpump_protocol fuelpump_warnings GTest::gtest_main)
target_include_directories(fuelpump_engine_link_tests PRIVATE ${PROJECT_SOURCE_DIR}/tools/hil_rig)
gtest_discover_tests(fuelpump_engine_link_tests PROPERTIES LABELS hil)

# tools/hil and its programs (UDP): the launcher owns its processes (SIGKILL,
# SIGTERM), a run writes complete outputs or fails naming the process, run
# lengths in both modes, fuelpump-engine's command line.
add_test(NAME hil.launcher_owns_processes
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/hil_launcher_owns.sh ${PROJECT_SOURCE_DIR}/tools/hil
          $<TARGET_FILE_DIR:fuelpump-sim> ${CMAKE_CURRENT_BINARY_DIR}/hil_owns)
add_test(NAME hil.no_stale_or_partial_outputs
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/hil_stale_outputs.sh ${PROJECT_SOURCE_DIR}/tools/hil
          $<TARGET_FILE_DIR:fuelpump-sim> ${CMAKE_CURRENT_BINARY_DIR}/hil_stale)
add_test(NAME hil.durations
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/hil_durations.sh ${PROJECT_SOURCE_DIR}/tools/hil
          $<TARGET_FILE_DIR:fuelpump-sim> ${CMAKE_CURRENT_BINARY_DIR}/hil_durations)
add_test(NAME hil.engine_command_line
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/engine_cli.sh $<TARGET_FILE_DIR:fuelpump-engine>
          ${CMAKE_CURRENT_BINARY_DIR}/engine_cli)
set_tests_properties(hil.launcher_owns_processes hil.no_stale_or_partial_outputs hil.durations
  PROPERTIES LABELS hil TIMEOUT 120 RESOURCE_LOCK hil_udp_ports)
set_tests_properties(hil.engine_command_line PROPERTIES LABELS hil TIMEOUT 60)

# Unit tests of the application's pieces on their own (test_cov_*: the branches
# the closed-loop tests do not reach, each with the behaviour it pins).
add_executable(fuelpump_cov_app_tests test_cov_fault_monitor.cpp test_cov_app.cpp)
target_link_libraries(fuelpump_cov_app_tests PRIVATE fuelpump_app fuelpump_warnings GTest::gtest_main)
target_include_directories(fuelpump_cov_app_tests PRIVATE ${PROJECT_SOURCE_DIR}/tools/hil_rig)
gtest_discover_tests(fuelpump_cov_app_tests PROPERTIES LABELS firmware)
