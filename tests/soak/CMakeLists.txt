# The soak of the HIL rig (issue 12).
# - fuelpump_soak_tests (label soak): the streamed logs of the rig's processes
#   (fuelpump-fw's bus log and step log, fuelpump-plant's plant.csv) write the
#   same bytes as the whole run written at the end, while the run goes, within
#   a fixed buffer.
# - hil.soak_short: tools/soak for 1e5 lockstep steps over UDP with a changing
#   fuel schedule; every process's VmRSS after the warm-up within 1 % at the end,
#   every frame answered, every counter exact (tools/soak's list), bit-identical
#   to fuelpump-sim. A run of 5 s simulated (5-10 s wall since the engine
#   controller left the round trip; 2e4 steps ran 1.5 s on a quiet host, and the
#   plant process then lived 0.4 s, too short for tools/soak's 0.5 s warm-up)
#   shows a log that grows per step (the old in-memory logs grew 250 B a step),
#   not slow growth: that is what the long run (tools/soak, default 1e7 steps) is for.
add_executable(fuelpump_soak_tests test_streaming_logs.cpp)
target_include_directories(fuelpump_soak_tests PRIVATE ${PROJECT_SOURCE_DIR}/firmware/linux)
target_link_libraries(fuelpump_soak_tests PRIVATE fuelpump_app fuelpump_hal_linux fuelpump_rig fuelpump_warnings GTest::gtest_main)
gtest_discover_tests(fuelpump_soak_tests PROPERTIES LABELS soak)

find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME hil.soak_short
  COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/soak --steps 100000 --port 15400
          --bin ${CMAKE_BINARY_DIR}/bin --out ${CMAKE_CURRENT_BINARY_DIR}/soak)
set_tests_properties(hil.soak_short PROPERTIES LABELS hil TIMEOUT 300 RESOURCE_LOCK hil_udp_ports)
