# Timing layer (hal/rt) and fuelpump-rtloop: what must hold on any machine.
# No test here asserts a wall-clock latency. Label: timing.
add_executable(fuelpump_timing_tests
  test_histogram.cpp
  test_spsc_ring.cpp
  test_periodic_accounting.cpp
  test_periodic_realtime.cpp
  test_rt_thread.cpp
  test_options.cpp
  test_report.cpp)
target_include_directories(fuelpump_timing_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fuelpump_timing_tests PRIVATE fuelpump_rt fuelpump_warnings GTest::gtest_main)
gtest_discover_tests(fuelpump_timing_tests PROPERTIES LABELS timing DISCOVERY_TIMEOUT 30)

add_executable(fuelpump_rtloop_cli_tests test_rtloop_cli.cpp)
target_link_libraries(fuelpump_rtloop_cli_tests PRIVATE fuelpump_warnings GTest::gtest_main)
target_compile_definitions(fuelpump_rtloop_cli_tests PRIVATE FUELPUMP_RTLOOP_PATH="$<TARGET_FILE:fuelpump-rtloop>")
add_dependencies(fuelpump_rtloop_cli_tests fuelpump-rtloop)
gtest_discover_tests(fuelpump_rtloop_cli_tests PROPERTIES LABELS timing DISCOVERY_TIMEOUT 30)

# tools/jitter end to end with 0.2 s runs (any python3: no plot here).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME timing.jitter_smoke
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_jitter.py
    --jitter ${CMAKE_CURRENT_SOURCE_DIR}/../../tools/jitter
    --rtloop $<TARGET_FILE:fuelpump-rtloop>
    --bin $<TARGET_FILE_DIR:fuelpump-fw>
    --workdir ${CMAKE_CURRENT_BINARY_DIR}/jitter_smoke)
set_tests_properties(timing.jitter_smoke PROPERTIES LABELS timing TIMEOUT 120)

# fuelpump-pwm-echo (tools/bench-rig's firmware stand-in) answers every SensorFrame of a
# lockstep plant run, at 20 and 10 kHz. Fixed UDP ports: label hil, the ports' lock.
add_test(NAME hil.pwm_echo_answers_every_frame
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/pwm_echo.sh $<TARGET_FILE_DIR:fuelpump-plant>
          ${CMAKE_CURRENT_BINARY_DIR}/pwm_echo)
set_tests_properties(hil.pwm_echo_answers_every_frame PROPERTIES LABELS hil TIMEOUT 60 RESOURCE_LOCK hil_udp_ports)
