# Control-core unit tests: one file per header of firmware/core.
set(FIRMWARE_TESTS
  test_scalar_math.cpp
  test_vsd.cpp
  test_observer.cpp
  test_flow_map.cpp
  test_field_weakening.cpp
  test_reference.cpp
  test_controllers.cpp)
add_executable(fuelpump_firmware_tests ${FIRMWARE_TESTS})
target_link_libraries(fuelpump_firmware_tests PRIVATE fuelpump_core fuelpump_warnings Eigen3::Eigen GTest::gtest_main)
gtest_discover_tests(fuelpump_firmware_tests PROPERTIES LABELS firmware)

# Fixed-point arithmetic layer (firmware/core/include/fuelpump/core/fixed):
# property tests against exact references over the whole input range.
add_executable(fuelpump_fixed_tests test_fixed_arith.cpp test_fixed_math.cpp)
target_link_libraries(fuelpump_fixed_tests PRIVATE fuelpump_core fuelpump_warnings GTest::gtest_main)
gtest_discover_tests(fuelpump_fixed_tests PROPERTIES LABELS firmware)

# The integer float boundary (core/fixed_float_bits.hpp: float32 bit patterns <->
# Q formats, what the application's fixed path uses) equal to the double-based one.
add_executable(fuelpump_fixed_float_bits_tests test_fixed_float_bits.cpp)
target_link_libraries(fuelpump_fixed_float_bits_tests PRIVATE fuelpump_core fuelpump_warnings GTest::gtest_main)
gtest_discover_tests(fuelpump_fixed_float_bits_tests PROPERTIES LABELS firmware)

# The integer ops compile for a Cortex-M3 with soft-float without a single
# float/double helper call (arm-none-eabi-nm on one object instantiating all).
find_program(FUELPUMP_ARM_GXX arm-none-eabi-g++)
find_program(FUELPUMP_ARM_NM arm-none-eabi-nm)
if(FUELPUMP_ARM_GXX AND FUELPUMP_ARM_NM)
  add_test(NAME firmware.fixed.m3_soft_float_integer_only
    COMMAND ${CMAKE_COMMAND} -DARM_GXX=${FUELPUMP_ARM_GXX} -DARM_NM=${FUELPUMP_ARM_NM}
            -DINCLUDE_DIR=${PROJECT_SOURCE_DIR}/firmware/core/include
            -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/test_fixed_m3_probe.cpp
            -DOBJECT=${CMAKE_CURRENT_BINARY_DIR}/fixed_m3_probe.o
            -P ${CMAKE_CURRENT_SOURCE_DIR}/test_fixed_m3_probe.cmake)
  set_tests_properties(firmware.fixed.m3_soft_float_integer_only PROPERTIES LABELS firmware)
else()
  message(STATUS "firmware.fixed.m3_soft_float_integer_only disabled: arm-none-eabi-g++ / -nm not found")
endif()

# The fixed-point drive (fixed_drive.hpp): each stage against its float twin in double,
# the five-phase stage (fixed_five_phase.hpp) against five_phase.hpp in double.
add_executable(fuelpump_fixed_drive_tests test_fixed_drive.cpp test_fixed_five_phase.cpp)
target_link_libraries(fuelpump_fixed_drive_tests PRIVATE fuelpump_core fuelpump_warnings GTest::gtest_main)
gtest_discover_tests(fuelpump_fixed_drive_tests PROPERTIES LABELS firmware)

# Tests that pin the control law (the slow-loop schedule, the PASMC adaptation):
# each kills a mutation of tools/mutate that the other tests let pass.
add_executable(fuelpump_control_law_pins test_control_law_pins.cpp)
target_link_libraries(fuelpump_control_law_pins PRIVATE fuelpump_app fuelpump_warnings GTest::gtest_main)
gtest_discover_tests(fuelpump_control_law_pins PROPERTIES LABELS firmware)

# The fixed-point current-safe command against its float reference, the five-phase
# x-y voltages against their model (test_cov_*: what the closed-loop tests do not pin).
add_executable(fuelpump_cov_fixed_tests test_cov_fixed_current_safe.cpp test_cov_five_phase.cpp test_cov_core.cpp)
target_link_libraries(fuelpump_cov_fixed_tests PRIVATE fuelpump_core fuelpump_warnings GTest::gtest_main)
gtest_discover_tests(fuelpump_cov_fixed_tests PROPERTIES LABELS firmware)
